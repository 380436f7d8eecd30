# Run the workflow on a SLURM cluster through snakemake-executor-plugin-slurm:
#
#     pip install -e '.[slurm]'       # the plugin, pinned in pyproject.toml
#     export SBATCH_ACCOUNT=...        # if your cluster wants one (sbatch reads it)
#     export SBATCH_PARTITION=...      # if not the cluster's default partition
#     snakemake --workflow-profile profiles/slurm all
#
# It assumes a file system shared by the submitting machine and every node, holding the
# checkout (results/, .snakemake/) and the Python environment (docs/cluster.md).
# `make test-cluster` runs the smoke build through it on a one-node SLURM that
# cluster/local-slurm.sh starts. A --workflow-profile replaces profiles/default (Snakemake
# uses one workflow profile), so the safe defaults of that profile are repeated here.

executor: slurm
# Jobs in the queue at once; each is one artefact or one group of cells (below).
jobs: 100
# No account is guessed from sacct (which needs SLURM's accounting database); sbatch takes
# SBATCH_ACCOUNT and SBATCH_PARTITION from the environment, where the cluster needs them.
slurm-no-account: true
# A job's runtime (minutes) and memory unless its rule says otherwise (the rule files give
# each rule its own, sized for the default scale).
default-resources:
  runtime: 30
  mem_mb: 2000
  disk_mb: 1000
# Longer limits where the paper's scale (config/paper.yaml) needs them, from measured costs
# (docs/performance.md; one 2-vCPU Intel core): a training of 1e6 steps at ~10 ms a step under
# load is ~3 h, 20 k SAE steps per layer on top; GFWA's ~330 evaluations of 1000 episodes
# are ~2 h on one core; a cell of 1000 episodes is under 10 min on one core. Twice that,
# since cluster nodes differ in speed.
set-resources:
  # One job per network (train.group: network, the default config's), or with
  # train.group: type 10 networks a job at the paper's scale: raise the runtime with the
  # group, or give the job more threads (set-threads; the weights do not depend on them).
  ensemble:
    runtime: 480
    mem_mb: 4000
    # With a GPU partition, a CUDA build of torch and config/gpu.yaml (train.device: cuda),
    # the trainings run there: uncomment, naming that partition.
    # slurm_partition: gpu
    # gpu: 1
  train:
    runtime: 10
    mem_mb: 1000
  evolve:
    runtime: 600
  cell:
    runtime: 30
    # one slot of its group's pool (below)
    group_slot: 1
# Worker processes per job where more pay (results never depend on them): the data set's
# episodes, and an evolution's fitness episodes (at the paper's scale ~1.2 M episodes of
# ~0.2 s: ~67 h on one core, ~4 h on 16). `--max-threads N` caps every job at N.
set-threads:
  dataset: 8
  evolve: 16
# Cells are many and short (250 at the paper's scale, most 3-60 s, the largest ~15 min on one
# core): they go out in groups of 16, each group one cluster job. Snakemake ignores groups when
# it runs locally.
groups:
  cell: cells
group-components:
  cells: 16
# A group job asks for what its cells need side by side, up to a pool local to each group job:
# 4 slots, so 4 cells at a time on 4 cores, 4 x 2 GB, and 4 layers x 30 minutes.
resources:
  group_slot: 4
set-resource-scopes:
  group_slot: local
# Same reason as in profiles/default: the code fingerprint in each job's params replaces the
# mtime-based "code" trigger.
rerun-triggers: [mtime, params, input, software-env]
# Independent cells keep running when one fails; incomplete jobs are rerun, not fatal.
keep-going: true
rerun-incomplete: true
# Shared file systems can be slow to show a finished job's outputs.
latency-wait: 60
# Resubmit a job that failed for reasons of the cluster (node failure, preemption) once.
retries: 1
# Print a failed job's log at the end.
show-failed-logs: true
