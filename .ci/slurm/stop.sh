#!/usr/bin/env bash
# Stop the single-node test cluster started by .ci/slurm/start.sh (slurmd, slurmctld, munged), by pid file.
#   bash .ci/slurm/stop.sh          # keeps state, config and packages; start.sh brings it back
set -euo pipefail
[[ $(id -u) -eq 0 ]] || { echo "slurm-ci: ERROR: must run as root" >&2; exit 1; }
stop() {  # stop PIDFILE NAME
    local pid i
    [[ -r $1 ]] || return 0
    pid=$(tr -dc '0-9' <"$1")
    if [[ -n $pid ]] && kill -0 "$pid" 2>/dev/null && [[ $(cat "/proc/$pid/comm" 2>/dev/null) == "$2" ]] \
        && [[ $(ps -o stat= -p "$pid" 2>/dev/null) != Z* ]]; then
        echo "stopping $2 (pid $pid)"
        kill -TERM "$pid"
        for i in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
        kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null || true
    fi
    rm -f "$1"
}
stop /run/slurm/slurmd.pid slurmd
stop /run/slurm/slurmctld.pid slurmctld
if [[ ${1:-} == --all ]]; then stop /run/munge/munged.pid munged; fi
