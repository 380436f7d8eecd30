# The workflow profile Snakemake applies by default (found through the link profiles/default,
# since the Snakefile sits at the repository root). Safe defaults for one 2-core machine; any
# of them can be overridden on the command line. `--workflow-profile none` ignores this file,
# `--workflow-profile profiles/slurm` replaces it for a cluster.

# The machines this project targets have 2 cores; `snakemake all` then needs no --cores.
cores: 2
# Drop the "code" rerun trigger: it compares script mtimes only and reruns everything after a
# fresh clone. Code changes still rerun what they affect: each rule's code fingerprint (the
# swarmcore functions it runs and its adapter script, swarmcore.codeprint.CodeFingerprinter) is
# part of its artefact's key and path and is passed as a param.
rerun-triggers: [mtime, params, input, software-env]
# A failed cell must not stop the other, independent cells of a long sweep.
keep-going: true
# Rerun jobs that a crash or Ctrl-C left incomplete instead of stopping with an error.
rerun-incomplete: true
# Print a failed job's log (the adapter scripts log there) at the end of the run.
show-failed-logs: true
# Print shell commands (the publish rules' copies) as they run.
printshellcmds: true
# Wait this long for output files on slow file systems before calling a job failed.
latency-wait: 5
# Run the `run:` rules (the publish copies, the verify target: local, a few lines of file
# checks each) in threads of this process instead of one new Snakemake process each, which
# parses the whole workflow again (about 4 s a job, 27 jobs in a smoke build). Jobs with a
# script run in their own Python process either way.
force-use-threads: true
