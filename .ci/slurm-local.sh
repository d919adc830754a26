#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for rodnet's Slurm tests.
#
#   .ci/slurm-local.sh start    # install (Debian packages, once), configure, start, wait for idle
#   .ci/slurm-local.sh stop     # cancel our jobs, stop exactly the daemons we started
#
# Everything lives in $RODNET_SLURM_DIR (default /tmp/rodnet-slurm): the config
# ($RODNET_SLURM_DIR/etc/slurm.conf: clients need SLURM_CONF set to it), a private
# munge, state, logs and pid files. RODNET_SLURM_MAX_ARRAY sets MaxArraySize
# (default 1001, Slurm's). No systemd is needed: the daemons are started by hand
# and stopped by their pid files only (never by name). `start` first stops what
# an earlier start left running.
set -euo pipefail
DIR=${RODNET_SLURM_DIR:-/tmp/rodnet-slurm}
MAX_ARRAY=${RODNET_SLURM_MAX_ARRAY:-1001}
HOST=$(hostname -s)
export SLURM_CONF=$DIR/etc/slurm.conf
MUNGE=$DIR/munge
SOCK=$MUNGE/munge.sock
START=$(date +%s%N)
say() { echo "[slurm-local $(( ($(date +%s%N) - START) / 1000000 )) ms] $*"; }

running() { # PID is alive and not a zombie
    local state
    state=$(sed 's/.*) //' "/proc/$1/stat" 2>/dev/null | cut -c1) || return 1
    [ -n "$state" ] && [ "$state" != Z ]
}

stop_by_pidfile() { # PIDFILE COMM: stop that PID, only if it is still the program named
    local file=$1 comm=$2 pid i
    [ -s "$file" ] || return 0
    pid=$(cat "$file")
    if [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$comm" ]; then
        kill "$pid" 2>/dev/null || true
        for i in $(seq 100); do running "$pid" || break; sleep 0.1; done
        if running "$pid"; then kill -9 "$pid" 2>/dev/null || true; fi
    fi
    rm -f "$file"
}

stop() {
    if [ -s "$DIR/run/slurmctld.pid" ] && [ -s "$SLURM_CONF" ] && command -v squeue >/dev/null; then
        local jobs i
        jobs=$(squeue -h -o %A 2>/dev/null | sort -u) || true
        if [ -n "$jobs" ]; then
            # shellcheck disable=SC2086
            scancel $jobs 2>/dev/null || true
            for i in $(seq 50); do squeue -h -o %A 2>/dev/null | grep -q . || break; sleep 0.2; done
        fi
    fi
    stop_by_pidfile "$DIR/run/slurmd.pid" slurmd
    stop_by_pidfile "$DIR/run/slurmctld.pid" slurmctld
    stop_by_pidfile "$MUNGE/munged.pid" munged
}

install_packages() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null &&
        command -v sbatch >/dev/null && command -v munged >/dev/null; then
        return 0
    fi
    # package scripts must start no daemon (there is no init system to own it)
    local policy=
    if [ ! -e /usr/sbin/policy-rc.d ]; then
        printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d
        chmod 755 /usr/sbin/policy-rc.d
        policy=1
    fi
    local rc=0 attempt
    # twice, a few seconds apart: a mirror's hiccup should not fail the run
    for attempt in 1 2; do
        rc=0
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
            --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null || rc=$?
        [ "$rc" -eq 0 ] && break
        [ "$attempt" -eq 1 ] && sleep 5
    done
    if [ -n "$policy" ]; then rm -f /usr/sbin/policy-rc.d; fi
    [ "$rc" -eq 0 ] || { echo "slurm-local: apt-get install failed ($rc)" >&2; exit "$rc"; }
    say "packages installed"
}

configure() {
    rm -rf "$DIR/etc" "$DIR/spool" "$DIR/log" "$DIR/run"
    mkdir -p "$DIR/etc" "$DIR/spool/ctld" "$DIR/spool/d" "$DIR/log" "$DIR/run"
    local node
    node=$(slurmd -C | head -n1)
    cat >"$SLURM_CONF" <<EOF
ClusterName=rodnet
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$DIR/spool/ctld
SlurmdSpoolDir=$DIR/spool/d
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
MinJobAge=600
KillWait=5
Waittime=0
MaxArraySize=$MAX_ARRAY
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
    install_packages
    stop
    configure
    install -d -m 0755 "$MUNGE" # munged needs o+x on its socket's folder
    [ -s "$MUNGE/munge.key" ] || mungekey -c -k "$MUNGE/munge.key"
    munged --socket="$SOCK" --key-file="$MUNGE/munge.key" --pid-file="$MUNGE/munged.pid" \
        --log-file="$MUNGE/munged.log" --seed-file="$MUNGE/munged.seed"
    munge -S "$SOCK" -n | unmunge -S "$SOCK" >/dev/null
    slurmctld -f "$SLURM_CONF"
    slurmd -f "$SLURM_CONF" -N "$HOST"
    local state= i
    for i in $(seq 120); do
        state=$(sinfo -h -n "$HOST" -o %T 2>/dev/null || true)
        [ "$state" = idle ] && break
        sleep 0.25
    done
    if [ "$state" != idle ]; then
        echo "slurm-local: node $HOST is '$state', not idle" >&2
        tail -n 20 "$DIR"/log/*.log "$MUNGE/munged.log" >&2 2>/dev/null || true
        stop
        exit 1
    fi
    say "cluster up (node $HOST idle, MaxArraySize=$MAX_ARRAY); export SLURM_CONF=$SLURM_CONF"
}

case "${1:-}" in
start) start ;;
stop) stop; say "stopped" ;;
*) echo "usage: $0 start|stop" >&2; exit 2 ;;
esac
