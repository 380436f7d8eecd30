#!/usr/bin/env bash
# A single-node SLURM cluster on this machine, for testing profiles/slurm (make test-cluster).
#
#     cluster/local-slurm.sh start    # install (Debian: slurm-wlm, munge), configure, start
#     cluster/local-slurm.sh status
#     cluster/local-slurm.sh stop     # stop the daemons and remove the cluster's files
#
# Root is needed (apt-get, munged, slurmd). The cluster's state, spool, logs and pid files are
# under $SLURM_LOCAL_DIR (default /tmp/swarmcore-slurm); its configuration is
# /etc/slurm/slurm.conf, where every SLURM command looks: inside a job the executor plugin
# clears the SLURM_* variables, SLURM_CONF with them, so a private path would not be found
# by the job's srun. An existing slurm.conf that this script did not write is never replaced.
# What was chosen and why:
#
# - No accounting database: snakemake-executor-plugin-slurm asks squeue for job states when
#   told (`slurm-status-command: squeue`) and needs no account with `slurm-no-account`; squeue
#   keeps a finished job for MinJobAge seconds, set high enough that the plugin sees every end.
# - proctrack/linuxproc and task/none: no cgroups in a container; cons_tres with CR_Core_Memory
#   so that jobs are placed by their cores and memory, as on a real cluster.
# - The node is this machine with its CPUs and 90% of its memory, in one partition "local".
set -euo pipefail

DIR=${SLURM_LOCAL_DIR:-/tmp/swarmcore-slurm}
CONF=/etc/slurm/slurm.conf
MARK="# written by swarmcore cluster/local-slurm.sh"
NODE=$(hostname -s)

install() {
    if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
    fi
}

configure() {
    mkdir -p "$DIR"/{state,spool,log,run} /etc/slurm
    if [ -f "$CONF" ] && ! grep -qx "$MARK" "$CONF"; then
        echo "local-slurm: $CONF exists and is not ours; not replacing it" >&2
        exit 1
    fi
    local cpus mem
    cpus=$(nproc)
    mem=$(awk '/MemTotal/ {printf "%d", $2 / 1024 * 0.9}' /proc/meminfo)
    cat >"$CONF" <<EOF
$MARK
ClusterName=swarmcore-local
SlurmctldHost=$NODE
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldPort=${SLURM_LOCAL_PORT:-6817}
SlurmdPort=$(( ${SLURM_LOCAL_PORT:-6817} + 1 ))
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MinJobAge=3600
SchedulerType=sched/backfill
NodeName=$NODE CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
}

start_munge() {
    if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
        return
    fi
    if [ ! -s /etc/munge/munge.key ]; then
        dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
    fi
    chown munge:munge /etc/munge/munge.key
    chmod 400 /etc/munge/munge.key
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 50); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && return
        sleep 0.1
    done
    echo "local-slurm: munged did not start" >&2
    exit 1
}

start() {
    install
    configure
    start_munge
    slurmctld
    slurmd
    for _ in $(seq 100); do
        if sinfo -h -o %t 2>/dev/null | grep -qx idle; then
            echo "local-slurm: up ($(sinfo -h -o '%P %D node(s) %c CPUs %m MB'))"
            return
        fi
        sleep 0.2
    done
    echo "local-slurm: the node did not come up; see $DIR/log" >&2
    tail -n 20 "$DIR"/log/*.log >&2 || true
    exit 1
}

stop() {
    if [ -f "$CONF" ] && grep -qx "$MARK" "$CONF"; then
        scancel --full --user "$(id -un)" 2>/dev/null || true
    fi
    local pid
    for name in slurmd slurmctld; do
        pid=$(cat "$DIR/run/$name.pid" 2>/dev/null || true)
        if [ -n "$pid" ]; then
            kill "$pid" 2>/dev/null || true
            for _ in $(seq 50); do
                kill -0 "$pid" 2>/dev/null || break
                sleep 0.1
            done
        fi
    done
    if [ -f "$CONF" ] && grep -qx "$MARK" "$CONF"; then
        rm -f "$CONF"
    fi
    rm -rf "$DIR"
    echo "local-slurm: stopped"
}

case "${1:-}" in
    start) start ;;
    stop) stop ;;
    status) sinfo && squeue ;;
    *)
        echo "usage: $0 start|stop|status" >&2
        exit 2
        ;;
esac
