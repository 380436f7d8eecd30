# yaml-language-server: $schema=../workflow/schemas/config.schema.yaml
# The paper's full scale: only the keys that differ from config.yaml.
#
# For every stage that exists today the default scale already is the paper's (DESIGN.md §6:
# 1000 episodes, 40 maps x 25 runs, per sweep cell; the paper's settings in every sweep), so
# nothing differs yet and this file is empty. The dataset, train, evaluate (Table 3: 3000
# episodes per network) and evolve stages add their paper-scale keys here when they land.
{}
