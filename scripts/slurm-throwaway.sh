# Sourced by the Slurm test: a throwaway single-node Slurm on localhost (munged, slurmctld and
# slurmd with a configuration in a temporary directory, free loopback ports, no cgroups), removed
# by slurm_throwaway_remove. Installs the distribution's slurm-wlm and munge when missing.
# Needs root (slurmd runs jobs as their submitter).
#   slurm_throwaway_start  -> sets SLURM_DIR and exports SLURM_CONF (sbatch, squeue, ... use it)

slurm_free_port() {
    python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'
}

slurm_throwaway_start() {
    if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
        echo "Slurm missing: installing the distribution's slurm-wlm and munge" >&2
        apt-get update -qq >&2
        DEBIAN_FRONTEND=noninteractive apt-get install -o DPkg::Lock::Timeout=600 -y -qq slurm-wlm munge >&2
    fi
    SLURM_DIR=$(mktemp -d /tmp/tether-slurm.XXXXXX)
    chmod 755 "$SLURM_DIR"
    mkdir -p "$SLURM_DIR/state" "$SLURM_DIR/spool" "$SLURM_DIR/munge"
    mungekey -c -k "$SLURM_DIR/munge/munge.key" 2>/dev/null \
        || dd if=/dev/urandom of="$SLURM_DIR/munge/munge.key" bs=1024 count=1 status=none
    chmod 700 "$SLURM_DIR/munge"
    chmod 600 "$SLURM_DIR/munge/munge.key"
    munged --force -S "$SLURM_DIR/munge/munge.sock" --key-file "$SLURM_DIR/munge/munge.key" \
        --pid-file "$SLURM_DIR/munge/munged.pid" --log-file "$SLURM_DIR/munge/munged.log" \
        --seed-file "$SLURM_DIR/munge/munged.seed" || return 1
    local host cpus
    host=$(hostname -s)
    cpus=$(nproc)
    cat >"$SLURM_DIR/slurm.conf" <<CONF
ClusterName=tether-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SLURM_DIR/munge/munge.sock
SlurmctldPort=$(slurm_free_port)
SlurmdPort=$(slurm_free_port)
StateSaveLocation=$SLURM_DIR/state
SlurmdSpoolDir=$SLURM_DIR/spool
SlurmctldPidFile=$SLURM_DIR/slurmctld.pid
SlurmdPidFile=$SLURM_DIR/slurmd.pid
SlurmctldLogFile=$SLURM_DIR/slurmctld.log
SlurmdLogFile=$SLURM_DIR/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
    export SLURM_CONF="$SLURM_DIR/slurm.conf"
    export SLURM_DIR
    slurmctld -f "$SLURM_CONF" || return 1
    slurmd -f "$SLURM_CONF" || return 1
    for _ in $(seq 1 100); do
        if sinfo -h -o '%t' 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then return 0; fi
        sleep 0.2
    done
    echo "the Slurm node did not come up:" >&2
    sinfo >&2
    tail -20 "$SLURM_DIR/slurmctld.log" "$SLURM_DIR/slurmd.log" >&2
    return 1
}

slurm_throwaway_remove() {
    if [ -n "${SLURM_DIR:-}" ] && [ -d "$SLURM_DIR" ]; then
        local f
        for f in slurmd.pid slurmctld.pid munge/munged.pid; do
            [ -f "$SLURM_DIR/$f" ] && kill "$(cat "$SLURM_DIR/$f")" 2>/dev/null
        done
        sleep 0.5
        rm -rf "$SLURM_DIR"
    fi
}
