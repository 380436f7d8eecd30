#!/usr/bin/env bash
# make test-cluster: the smoke build through SLURM (profiles/slurm on the one-node cluster of
# cluster/local-slurm.sh) against a local smoke build, table and figure byte for byte.
#
# Both builds run in fresh copies of this checkout's files (tracked and untracked, not
# results/, .snakemake/ or .venv/) under $TEST_CLUSTER_DIR (default: a temporary folder),
# with the environment's snakemake (.venv/bin first on PATH). The cluster is started, and
# stopped again whatever happens, unless one was already up (then it is left running).
# The one node has $(nproc) cores, fewer than the profile asks of a real cluster's nodes, so
# the cluster build caps every job's threads and each group's pool of cells at that
# (--max-threads, --resources group_slot=); it asks for job states with squeue (this cluster
# has no accounting database) and checks them every few seconds instead of every 40.
# Prints the wall time of each build, the number of cluster jobs submitted, and every file
# that differs; exits 1 if any does.
set -euo pipefail

REPO=$(cd "$(dirname "$0")/.." && pwd)
export PATH="$REPO/.venv/bin:$PATH"
WORK=${TEST_CLUSTER_DIR:-$(mktemp -d /tmp/swarmcore-test-cluster.XXXXXX)}
CPUS=$(nproc)
SMOKE=(all --configfile config/smoke.yaml)

started=0
if ! sinfo -h -o %t 2>/dev/null | grep -qx idle; then
    "$REPO/cluster/local-slurm.sh" start
    started=1
fi
cleanup() {
    if [ "$started" = 1 ]; then
        "$REPO/cluster/local-slurm.sh" stop
    fi
}
trap cleanup EXIT

copy() {
    mkdir -p "$1"
    (cd "$REPO" && git ls-files -z --cached --others --exclude-standard) |
        (cd "$REPO" && xargs -0 cp -a --parents -t "$1")
}

copy "$WORK/local"
copy "$WORK/cluster"

t0=$(date +%s)
(cd "$WORK/local" && snakemake --cores "$CPUS" "${SMOKE[@]}" >"$WORK/local.log" 2>&1) || {
    tail -n 30 "$WORK/local.log"
    echo "test-cluster: the local build failed ($WORK/local.log)" >&2
    exit 1
}
t1=$(date +%s)
(cd "$WORK/cluster" &&
    snakemake --workflow-profile profiles/slurm "${SMOKE[@]}" \
        --slurm-status-command squeue --slurm-init-seconds-before-status-checks 5 \
        --resources group_slot="$CPUS" \
        --max-threads "$CPUS" >"$WORK/cluster.log" 2>&1) || {
    tail -n 30 "$WORK/cluster.log"
    echo "test-cluster: the build through SLURM failed ($WORK/cluster.log)" >&2
    exit 1
}
t2=$(date +%s)

submitted=$(grep -c "has been submitted with SLURM jobid" "$WORK/cluster.log" || true)
echo "test-cluster: local build $((t1 - t0)) s, build through SLURM $((t2 - t1)) s," \
    "$submitted cluster jobs"
differ=0
compared=0
while IFS= read -r -d '' f; do
    compared=$((compared + 1))
    if ! cmp -s "$WORK/local/$f" "$WORK/cluster/$f"; then
        echo "test-cluster: differs: $f"
        differ=$((differ + 1))
    fi
done < <(cd "$WORK/local" &&
    find results/tables results/figures results/report -type f ! -name '*provenance.json' -print0)
echo "test-cluster: $compared published files compared, $differ differ"
[ "$differ" = 0 ]
