# Run the same workflow on a SLURM cluster through snakemake-executor-plugin-slurm:
#
#     pip install -e '.[slurm]'       # the plugin, pinned in pyproject.toml
#     snakemake --workflow-profile profiles/slurm all
#
# A --workflow-profile replaces profiles/default (Snakemake uses one workflow profile), so the
# safe defaults of that profile are repeated here. Edit the two slurm_* values first.

# Submit every job (except the local publish and target rules) with sbatch.
executor: slurm
# Jobs in the queue at once; a sweep at the paper's scale has 30 cells per strategy.
jobs: 100
# Account and partition of your cluster (placeholders); a job's runtime (minutes) and memory
# unless its rule says otherwise (sweeps.smk, figures.smk give their own).
default-resources:
  slurm_account: "your_account"
  slurm_partition: "your_partition"
  runtime: 30
  mem_mb: 2000
  disk_mb: 1000
# A simulation job uses its threads as worker processes (swarmcore.simulate(workers=...)):
# give each cell 4 cores on the cluster; the results do not depend on it.
set-threads:
  cell: 4
# Ask SLURM for matching CPUs and a little more time per cell with 4 workers.
set-resources:
  cell:
    cpus_per_task: 4
    runtime: 20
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
