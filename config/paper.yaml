# yaml-language-server: $schema=../workflow/schemas/config.schema.yaml
# The paper's full scale: only the keys that differ from config.yaml (nested keys merge).
#
# The sweeps already run at the paper's scale by default (docs/design.md §6: 40 maps x 25 runs per
# cell, the paper's settings). What differs is learning: ten networks per type trained up to
# the paper's 1e6 steps with Eq. 3's own decay, 3000 episodes per network for Table 3, and
# GFWA's fitness over 40 maps x 25 runs for 100 generations (1201 evaluations; the paper does
# not print its budget). Expect days on 2 cores: run it on a cluster (profiles/slurm) or with
# a GPU for the trainings (README, "The paper's scale").
train:
  networks: 10
  config: {max_steps: 1000000, eval_every: 5000, sae_steps: 20000, lr_decay: 100000}
table3: {maps: 120, runs_per_map: 25}
evolve:
  generations: 100
  fitness: {maps: 40, runs_per_map: 25}
  remeasure: {maps: 40, runs_per_map: 25, points: 11}
