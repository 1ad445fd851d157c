#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for the farm test and for trying render-farm.sh.
#
#   local-cluster.sh install   apt-get Debian's slurmctld slurmd slurm-client munge when missing
#   local-cluster.sh start     install if needed, write the config, start munged, slurmctld and
#                              slurmd, wait until the node is idle; prints the SLURM_CONF line
#   local-cluster.sh env       print `export SLURM_CONF=...` for the clients (eval it)
#   local-cluster.sh status    the daemons' PIDs and the node's state
#   local-cluster.sh stop      cancel the cluster's jobs, stop the daemons by the PIDs that
#                              start recorded and wait until they have exited
#
# Everything lives under one folder, $SAHARA_SLURM_DIR (default ${TMPDIR:-/tmp}/sahara-slurm):
# conf/slurm.conf, state/, spool/, log/, run/*.pid, and munge/ with its own key and socket, so
# nothing in /etc, /run or /var is touched and a system munged or Slurm, if any, is left alone.
# The node is this host under its short name (`hostname -s`, address 127.0.0.1: no DNS) with
# the CPUs and memory `slurmd -C` finds; proctrack/linuxproc and task/none (no cgroups: task/none
# does not confine a job to its CPUs, so jobs must pass their thread count), select/cons_tres
# (CR_Core), no accounting (no slurmdbd, so no sacct). The ports are the first free pair from
# 6817 up (SAHARA_SLURM_PORT to start elsewhere). Start and stop need root: slurmd runs jobs as
# their submitters, and munged runs as the `munge` user, as it insists.
set -euo pipefail

DIR="${SAHARA_SLURM_DIR:-${TMPDIR:-/tmp}/sahara-slurm}"
CONF="$DIR/conf/slurm.conf"
PACKAGES=(slurmctld slurmd slurm-client munge)
# The daemons, in start order (stop goes the other way).
DAEMONS=(munged slurmctld slurmd)

die() {
    echo "local-cluster.sh: $*" >&2
    exit 1
}

need_root() {
    [[ $(id -u) -eq 0 ]] || die "$1 needs root (slurmd and munged run as root and as munge)"
}

missing_packages() {
    local p missing=()
    for p in "${PACKAGES[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' ||
            missing+=("$p")
    done
    echo "${missing[*]}"
}

cmd_install() {
    local missing
    read -r -a missing <<<"$(missing_packages)"
    if ((${#missing[@]} == 0)); then
        echo "local-cluster.sh: ${PACKAGES[*]} already installed"
        return
    fi
    need_root install
    command -v apt-get >/dev/null || die "missing ${missing[*]} and no apt-get to install them"
    echo "local-cluster.sh: installing ${missing[*]}"
    # A machine without an init system has the daemons' services refused, which is what we want:
    # start runs its own.
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" \
        >"${TMPDIR:-/tmp}/sahara-slurm-apt.log" 2>&1 ||
        { tail -n 20 "${TMPDIR:-/tmp}/sahara-slurm-apt.log" >&2; die "apt-get install failed"; }
}

# The PID recorded for daemon $1, if that process is still alive and still that daemon.
live_pid() {
    local f="$DIR/run/$1.pid" pid comm
    [[ -f $f ]] || return 1
    pid=$(<"$f")
    [[ $pid =~ ^[0-9]+$ ]] || return 1
    comm=$(cat "/proc/$pid/comm" 2>/dev/null) || return 1
    [[ $comm == "$1" ]]
    echo "$pid"
}

port_in_use() {
    ss -Hltn "sport = :$1" 2>/dev/null | grep -q .
}

free_port_pair() {
    local p="${SAHARA_SLURM_PORT:-6817}" last=$((${SAHARA_SLURM_PORT:-6817} + 200))
    while ((p < last)); do
        if ! port_in_use "$p" && ! port_in_use $((p + 1)); then
            echo "$p"
            return
        fi
        p=$((p + 2))
    done
    die "no two free ports between ${SAHARA_SLURM_PORT:-6817} and $last"
}

write_conf() {
    local host node port
    host=$(hostname -s)
    # slurmd -C prints the node's line (NodeName=... CPUs=... RealMemory=...) and an UpTime line.
    node=$(slurmd -C | grep '^NodeName=')
    [[ $node == "NodeName=$host "* ]] || die "slurmd -C names the node '${node%% *}', not $host"
    port=$(free_port_pair)
    cat >"$CONF" <<EOF
# Written by scripts/slurm/local-cluster.sh: a one-node cluster on $host for sahara's farm test.
ClusterName=sahara-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$DIR/munge/run/munge.socket
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/run/slurmctld.daemon.pid
SlurmdPidFile=$DIR/run/slurmd.daemon.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
SwitchType=switch/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
# Schedule a batch job as soon as a CPU frees (the default lets it wait up to 3 s, per tile).
SchedulerParameters=batch_sched_delay=0
ReturnToService=2
# A finished job's record stays this long (s) for scontrol show job, which render-farm.sh reads.
MinJobAge=3600
KillWait=5
InactiveLimit=0
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

# Start daemon $1 in the foreground of a background job (command in the rest), recording its PID.
launch() {
    local name=$1
    shift
    setsid "$@" >"$DIR/log/$name.out" 2>&1 </dev/null &
    echo $! >"$DIR/run/$name.pid"
}

# Wait up to $2 seconds for condition command $1 (a function name) to succeed.
wait_for() {
    local i
    for ((i = 0; i < $2 * 5; i++)); do
        "$1" && return 0
        sleep 0.2
    done
    return 1
}

munge_up() { [[ -S $DIR/munge/run/munge.socket ]]; }
ctld_up() { scontrol ping 2>/dev/null | grep -q 'is UP'; }
node_idle() { [[ $(sinfo -h -N -n "$(hostname -s)" -o %T 2>/dev/null) == idle ]]; }

failed_start() {
    local f
    echo "local-cluster.sh: $1; the logs' last lines:" >&2
    for f in "$DIR"/log/*; do
        echo "== $f" >&2
        tail -n 15 "$f" >&2
    done
    stop_daemons
    exit 1
}

cmd_start() {
    need_root start
    local d
    for d in "${DAEMONS[@]}"; do
        if pid=$(live_pid "$d"); then
            die "$d is already running (PID $pid) under $DIR: stop first"
        fi
    done
    [[ -z $(missing_packages) ]] || cmd_install
    # A fresh tree: the known subfolders only, never the folder itself (it may be the user's).
    mkdir -p "$DIR"
    rm -rf "${DIR:?}"/{conf,state,spool,log,run,munge}
    mkdir -p "$DIR"/{conf,state,spool,log,run} "$DIR"/munge/{etc,lib,log,run}
    # munged refuses group- or world-writable folders on its paths and a key others can read.
    chmod 755 "$DIR"
    dd if=/dev/urandom of="$DIR/munge/etc/munge.key" bs=1024 count=1 status=none
    chown -R munge:munge "$DIR/munge"
    chmod 700 "$DIR"/munge/{etc,lib,log}
    chmod 755 "$DIR/munge" "$DIR/munge/run"
    chmod 400 "$DIR/munge/etc/munge.key"
    setpriv --reuid=munge --regid=munge --init-groups -- test -r "$DIR/munge/etc/munge.key" ||
        die "the munge user cannot reach $DIR/munge: let it search every folder above (chmod o+x)"
    write_conf
    export SLURM_CONF="$CONF"

    launch munged setpriv --reuid=munge --regid=munge --init-groups -- munged --foreground \
        --key-file="$DIR/munge/etc/munge.key" --socket="$DIR/munge/run/munge.socket" \
        --pid-file="$DIR/munge/run/munged.pid" --log-file="$DIR/munge/log/munged.log" \
        --seed-file="$DIR/munge/lib/munged.seed"
    wait_for munge_up 20 || failed_start "munged did not open its socket"
    launch slurmctld slurmctld -D -i -f "$CONF"
    wait_for ctld_up 30 || failed_start "slurmctld did not answer"
    launch slurmd slurmd -D -f "$CONF" -N "$(hostname -s)"
    wait_for node_idle 60 || failed_start "the node did not become idle"
    echo "local-cluster.sh: node $(hostname -s) idle, $(sinfo -h -N -o '%c CPUs, %m MB') under $DIR"
    echo "export SLURM_CONF=$CONF"
}

# Stop the daemons by their recorded PIDs, slurmd first, and wait until each has exited.
stop_daemons() {
    local i d pid
    for ((i = ${#DAEMONS[@]} - 1; i >= 0; i--)); do
        d=${DAEMONS[i]}
        pid=$(live_pid "$d") || continue
        kill -TERM "$pid" 2>/dev/null || true
        if ! wait_pid "$pid" 20; then
            echo "local-cluster.sh: $d (PID $pid) ignored SIGTERM for 20 s: SIGKILL" >&2
            kill -KILL "$pid" 2>/dev/null || true
            wait_pid "$pid" 10 || die "$d (PID $pid) is still running"
        fi
        echo "local-cluster.sh: stopped $d (PID $pid)"
        rm -f "$DIR/run/$d.pid"
    done
}

# Wait up to $2 seconds for process $1 to exit.
wait_pid() {
    local i
    for ((i = 0; i < $2 * 10; i++)); do
        kill -0 "$1" 2>/dev/null || return 0
        sleep 0.1
    done
    return 1
}

cmd_stop() {
    local ids
    if live_pid slurmctld >/dev/null; then
        export SLURM_CONF="$CONF"
        # The cluster's own jobs, so that no job step outlives slurmd.
        ids=$(squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ')
        if [[ -n $ids ]]; then
            echo "local-cluster.sh: cancelling jobs $ids"
            # shellcheck disable=SC2086
            scancel $ids 2>/dev/null || true
            local i
            for ((i = 0; i < 100; i++)); do
                [[ -z $(squeue -h -o %A 2>/dev/null) ]] && break
                sleep 0.2
            done
        fi
    fi
    stop_daemons
}

cmd_status() {
    local d pid up=0
    for d in "${DAEMONS[@]}"; do
        if pid=$(live_pid "$d"); then
            echo "$d: running, PID $pid"
            up=1
        else
            echo "$d: not running"
        fi
    done
    if ((up)) && [[ -f $CONF ]]; then
        SLURM_CONF="$CONF" sinfo -N -o '%N %T %c %m' || true
    fi
}

case "${1:-}" in
    install) cmd_install ;;
    start) cmd_start ;;
    stop) cmd_stop ;;
    status) cmd_status ;;
    env) echo "export SLURM_CONF=$CONF" ;;
    *)
        echo "usage: local-cluster.sh install|start|stop|status|env   (folder: $DIR)" >&2
        exit 2
        ;;
esac
