#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for trying `--executor slurm` and for its tests
# (docs/cluster.md). Needs root; works without systemd.
#   scripts/slurm-local.sh start    install slurm-wlm and munge if missing (apt-get), configure,
#                                   start munged, slurmctld and slurmd; wait until the node is idle
#   scripts/slurm-local.sh stop     stop the daemons that `start` started (and only those)
#   scripts/slurm-local.sh status   what runs, and sinfo
# `start` is idempotent and serialised with a lock file: concurrent callers (parallel tests)
# wait for the first one, and a running cluster is left as it is. (The daemons must not inherit
# the lock's file descriptor, or they would hold the lock for ever: hence the `9>&-`.)
set -euo pipefail

state=/run/yamor-slurm            # what `start` started, one file per daemon
lock=/run/yamor-slurm.lock
conf=/etc/slurm/slurm.conf
marker="# Written by yamor's scripts/slurm-local.sh (a one-node test cluster)."

log() { echo "slurm-local: $*" >&2; }

alive() { # alive PIDFILE: the pid in the file names a live process
    [[ -s "$1" ]] && kill -0 "$(cat "$1")" 2>/dev/null
}

install_packages() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null; then
        return
    fi
    log "installing slurm-wlm and munge"
    apt-get update -q >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >&2
}

start_munge() {
    mkdir -p /etc/munge /run/munge /var/lib/munge /var/log/munge
    if [[ ! -s /etc/munge/munge.key ]]; then
        head -c 1024 /dev/urandom >/etc/munge/munge.key
        chmod 400 /etc/munge/munge.key
    fi
    chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge
    if alive /run/munge/munged.pid; then
        return
    fi
    log "starting munged"
    runuser -u munge -- munged 9>&-
    touch "$state/munged"
}

write_config() {
    if [[ -f "$conf" ]] && ! grep -qF "$marker" "$conf"; then
        log "$conf exists and was not written by this script; leaving it (and this machine's Slurm) alone"
        exit 1
    fi
    local host cpus mem
    host=$(hostname)
    cpus=$(nproc)
    mem=$(( $(awk '/MemTotal/ {print int($2 / 1024)}' /proc/meminfo) - 1024 ))
    mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
    local text
    text="$marker
ClusterName=yamor
SlurmctldHost=$host
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
ReturnToService=2
SlurmUser=root
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
MinJobAge=300
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP"
    if [[ ! -f "$conf" ]] || [[ "$(cat "$conf")" != "$text" ]]; then
        printf '%s\n' "$text" >"$conf"
    fi
}

wait_idle() {
    local host
    host=$(hostname)
    for _ in $(seq 1 60); do
        local s
        s=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
        case "$s" in
            idle*|mix*|alloc*) return 0 ;;
            down*|drain*) scontrol update nodename="$host" state=resume 2>/dev/null || true ;;
        esac
        sleep 0.5
    done
    log "the node did not become idle within 30 s (see /var/log/slurm/)"
    sinfo >&2 || true
    exit 1
}

start() {
    [[ $(id -u) == 0 ]] || { log "start needs root"; exit 1; }
    mkdir -p "$state"
    exec 9>"$lock"
    flock 9
    install_packages
    start_munge
    write_config
    if ! alive /run/slurmctld.pid; then
        log "starting slurmctld"
        slurmctld 9>&-
        touch "$state/slurmctld"
    fi
    if ! alive /run/slurmd.pid; then
        log "starting slurmd"
        slurmd 9>&-
        touch "$state/slurmd"
    fi
    wait_idle
}

stop_one() { # stop_one NAME PIDFILE
    if [[ -f "$state/$1" ]]; then
        if alive "$2"; then
            log "stopping $1"
            local pid
            pid=$(cat "$2")
            kill "$pid"
            for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        fi
        rm -f "$state/$1"
    fi
}

stop() {
    mkdir -p "$state"
    exec 9>"$lock"
    flock 9
    stop_one slurmd /run/slurmd.pid
    stop_one slurmctld /run/slurmctld.pid
    stop_one munged /run/munge/munged.pid
}

status() {
    for d in munged:/run/munge/munged.pid slurmctld:/run/slurmctld.pid slurmd:/run/slurmd.pid; do
        if alive "${d#*:}"; then echo "${d%%:*}: running (pid $(cat "${d#*:}"))"; else echo "${d%%:*}: not running"; fi
    done
    if command -v sinfo >/dev/null; then sinfo || true; fi
}

case "${1:-}" in
    start) start ;;
    stop) stop ;;
    status) status ;;
    *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
