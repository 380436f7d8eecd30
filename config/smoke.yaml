# yaml-language-server: $schema=../workflow/schemas/config.schema.yaml
# Smoke scale: every rule that exists at toy scale, `all` in well under 3 minutes on 2 cores
# (the tests run it). Only the keys that differ from config.yaml.

# The target strategy alone in the sweeps (RNS is trained, chosen and evolved all the same;
# the learned strategies' cells and the rank-sum tests are covered by the unit tests). Every
# job costs ~2 s of start-up (workflow/README.md), so the smoke keeps the job count low.
strategies: [pfsms]
# Toy networks wander: a short cap keeps their cells cheap (censored episodes are counted).
max_iters: 300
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
# Stage 1 and 2 at toy scale: 20 k samples, one short training per type, 2 generations
# (nested keys merge into config.yaml's).
dataset: {samples: 20000, first_samples: 800}
train:
  types: [ReLU_NoSAE, SeLU_SAE]
  networks: 1
  group: all  # the two types in one job: the grouped path runs in every smoke build
  config: {max_steps: 300, eval_every: 100, sae_steps: 50, batch: 100}
table3: {maps: 4, runs_per_map: 5}
evolve:
  optimisers: [gfwa]
  generations: 1
  race: {challengers: 2, blocks: 2}
  fitness: {maps: 2, runs_per_map: 2}
  remeasure: {maps: 2, runs_per_map: 2, points: 2}
# DAgger (target dagger, not in `all`) at toy scale: two rounds of 2000 states, short fine-tunings.
dagger:
  rounds: 2
  samples: 2000
  per_episode: 100
  steps: 50
  threads: 2
  evaluation: {maps: 2, runs_per_map: 2}
