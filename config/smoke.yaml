# yaml-language-server: $schema=../workflow/schemas/config.schema.yaml
# Smoke scale: every rule that exists at toy scale, `all` in well under 3 minutes on 2 cores
# (the tests run it). Only the keys that differ from config.yaml.

# The target strategy alone: every rule runs; the other strategies go through the same rules.
strategies: [pfsms]
# 4 maps x 5 runs = 20 episodes per cell.
maps: 4
runs_per_map: 5
# Cells are tiny: two single-process jobs at a time beat one job with two workers.
workers: 1
# Two settings per sweep (the fewest a slope needs). With the defaults (50 robots, 10 targets,
# 10 collection times) shared by three sweeps, that is 6 distinct cells in all.
sweeps:
  population: [50, 100]
  targets: [1, 10]
  collect: [1, 10]
