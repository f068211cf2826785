#!/usr/bin/env bash
# Start (or check) a real single-node SLURM cluster on this machine: munge + slurmctld + slurmd.
#
#   sudo bash .ci/slurm/start.sh        # idempotent: a no-op when the cluster is already healthy
#
# - installs slurmctld, slurmd, slurm-client and munge with apt when any of them is missing;
# - renders .ci/slurm/slurm.conf.in to /etc/slurm/slurm.conf (host name and CPU/memory layout from
#   `hostname -s` and `slurmd -C`); a changed config restarts the daemons;
# - starts whatever daemon is dead (no systemd needed), resumes a DOWN/DRAINED node,
#   then waits until test jobs run (srun, and sbatch polled via squeue), at most $SLURM_CI_TIMEOUT s (60);
# - on failure prints the daemon logs and exits non-zero.
#
# Environment: SLURM_CI_PARTITION (debug), SLURM_CI_TIMEOUT (60), SLURM_CI_SKIP_INSTALL=1 (never run apt).
# Prints "SLURM_CI key=value" lines at the end (partition, node, cpus, memory) for the test fixture.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
PARTITION="${SLURM_CI_PARTITION:-debug}"
TIMEOUT="${SLURM_CI_TIMEOUT:-60}"
CONF=/etc/slurm/slurm.conf
SPOOL=/var/spool/slurm-ci
LOGDIR=/var/log/slurm
RUNDIR=/run/slurm
MUNGE_RUNDIR=/run/munge
MUNGE_KEY=/etc/munge/munge.key
MUNGE_LOG=/var/log/munge/munged.log
CTLD_LOG="$LOGDIR/slurmctld.log"
SLURMD_LOG="$LOGDIR/slurmd.log"
LOCK=/run/slurm-ci.lock
LOGDIR_APT=/tmp/slurm-ci-apt.log
SMOKE=slurm-ci-smoke   # job name of the test jobs

T0=${EPOCHREALTIME/./}
log() { local us=$(( ${EPOCHREALTIME/./} - T0 )); printf '[slurm-ci %d.%01ds] %s\n' $((us / 1000000)) $((us / 100000 % 10)) "$*"; }
die() { echo "slurm-ci: ERROR: $*" >&2; diagnostics >&2; exit 1; }

diagnostics() {
    echo "================ SLURM diagnostics ================"
    echo "--- processes"
    ps -eo pid,user,args | grep -E '[m]unged|[s]lurmctld|[s]lurmd' || echo "(no munged/slurmctld/slurmd running)"
    echo "--- munge -n | unmunge"
    (munge -n 2>&1 | unmunge 2>&1 | head -5) || true
    echo "--- scontrol ping";      timeout 5 scontrol ping 2>&1 || true
    echo "--- sinfo";             timeout 5 sinfo -N -l 2>&1 || true
    echo "--- scontrol show node"; timeout 5 scontrol show node 2>&1 || true
    echo "--- squeue";            timeout 5 squeue --states=all 2>&1 | tail -20 || true
    for f in "$MUNGE_LOG" "$CTLD_LOG" "$SLURMD_LOG" "$LOGDIR"/*.out; do
        echo "--- tail -40 $f"
        tail -n 40 "$f" 2>/dev/null || echo "(missing)"
    done
    echo "--- $CONF"
    cat "$CONF" 2>/dev/null || echo "(missing)"
    echo "==================================================="
}

[[ $(id -u) -eq 0 ]] || { echo "slurm-ci: ERROR: must run as root (it installs packages and starts daemons)" >&2; exit 1; }

# One run at a time (parallel test workers may call this concurrently).
# (fd 9 must not leak into the daemons, or they would hold the lock forever: see "9>&-" below)
exec 9>"$LOCK"
flock -w 300 9 || { echo "slurm-ci: ERROR: could not acquire $LOCK" >&2; exit 1; }

# ---------------------------------------------------------------- packages
need_install=0
for exe in /usr/sbin/slurmctld /usr/sbin/slurmd /usr/sbin/munged /usr/bin/munge /usr/bin/sbatch /usr/bin/squeue /usr/bin/srun /usr/bin/sinfo /usr/bin/scontrol; do
    [[ -x $exe ]] || need_install=1
done
if (( need_install )); then
    [[ ${SLURM_CI_SKIP_INSTALL:-0} == 1 ]] && die "SLURM packages missing and SLURM_CI_SKIP_INSTALL=1"
    log "installing slurmctld slurmd slurm-client munge (apt)"
    export DEBIAN_FRONTEND=noninteractive
    APT=(apt-get -o DPkg::Lock::Timeout=300 -o Acquire::Retries=3)
    ok=0
    for attempt in 1 2 3; do
        if "${APT[@]}" update -qq && "${APT[@]}" install -y -qq --no-install-recommends \
                slurmctld slurmd slurm-client munge >"$LOGDIR_APT" 2>&1; then
            ok=1; break
        fi
        log "apt-get failed (attempt $attempt); retrying"; sleep 5
    done
    (( ok )) || { cat "$LOGDIR_APT" >&2; die "apt-get install slurmctld slurmd slurm-client munge failed"; }
fi

# ---------------------------------------------------------------- munge key + dirs
if [[ ! -s $MUNGE_KEY ]]; then
    log "creating munge key"
    mkdir -p /etc/munge
    if command -v mungekey >/dev/null; then
        mungekey --create --keyfile="$MUNGE_KEY" --force
    else
        dd if=/dev/urandom of="$MUNGE_KEY" bs=1 count=1024 status=none
    fi
fi
chown munge:munge /etc/munge "$MUNGE_KEY"
chmod 0700 /etc/munge
chmod 0400 "$MUNGE_KEY"
mkdir -p "$MUNGE_RUNDIR" /var/lib/munge /var/log/munge
chown munge:munge "$MUNGE_RUNDIR" /var/lib/munge /var/log/munge
[[ -e $MUNGE_LOG ]] && chown munge:munge "$MUNGE_LOG"
chmod 0755 "$MUNGE_RUNDIR"
mkdir -p "$SPOOL/slurmctld" "$SPOOL/slurmd" "$LOGDIR" "$RUNDIR" /etc/slurm

# ---------------------------------------------------------------- config
NODE=$(hostname -s)
if getent hosts "$NODE" >/dev/null; then
    ADDR=$(getent hosts "$NODE" | awk '{print $1; exit}')
else
    ADDR=127.0.0.1
fi
# slurmd -C prints the hardware as slurmd sees it, e.g.
#   NodeName=vm CPUs=2 Boards=1 SocketsPerBoard=1 CoresPerSocket=2 ThreadsPerCore=1 RealMemory=24105
HW=$(slurmd -C 2>/dev/null | head -1) || true
hw() { sed -n "s/.*\b$1=\([0-9]*\).*/\1/p" <<<"$HW"; }
CPUS=$(hw CPUs); BOARDS=$(hw Boards); SOCKETS=$(hw SocketsPerBoard); CORES=$(hw CoresPerSocket)
THREADS=$(hw ThreadsPerCore); REALMEM=$(hw RealMemory)
if [[ -z $CPUS || -z $CORES || -z $REALMEM ]]; then
    CPUS=$(nproc); BOARDS=1; SOCKETS=1; CORES=$CPUS; THREADS=1
    REALMEM=$(awk '/^MemTotal/ {print int($2/1024)}' /proc/meminfo)
fi
# A bit below the real memory (slurmd marks the node invalid if RealMemory exceeds what it finds).
MEM=$(( REALMEM - (REALMEM / 20 > 512 ? REALMEM / 20 : 512) ))
(( MEM > 256 )) || MEM=$(( REALMEM * 3 / 4 ))

RENDERED=$(mktemp)
trap 'rm -f "$RENDERED"' EXIT
sed -e "s|@NODE@|$NODE|g" -e "s|@ADDR@|$ADDR|g" -e "s|@CPUS@|$CPUS|g" -e "s|@BOARDS@|$BOARDS|g" \
    -e "s|@SOCKETS@|$SOCKETS|g" -e "s|@CORES@|$CORES|g" -e "s|@THREADS@|$THREADS|g" -e "s|@MEM@|$MEM|g" \
    -e "s|@PARTITION@|$PARTITION|g" -e "s|@SPOOL@|$SPOOL|g" -e "s|@LOGDIR@|$LOGDIR|g" -e "s|@RUNDIR@|$RUNDIR|g" \
    "$HERE/slurm.conf.in" >"$RENDERED"
config_changed=0
if ! cmp -s "$RENDERED" "$CONF"; then
    config_changed=1
    install -m 0644 "$RENDERED" "$CONF"
    log "wrote $CONF (node $NODE/$ADDR, $CPUS CPUs, RealMemory=$MEM MB, partition $PARTITION)"
fi

# ---------------------------------------------------------------- helpers
# pid from a pid file if that process is alive and is the expected program
alive_pid() {  # alive_pid PIDFILE NAME
    local pid
    [[ -r $1 ]] || return 1
    pid=$(tr -dc '0-9' <"$1")
    [[ -n $pid ]] && kill -0 "$pid" 2>/dev/null && [[ $(cat "/proc/$pid/comm" 2>/dev/null) == "$2" ]] || return 1
    # A killed daemon can linger as a zombie (the sandbox's PID 1 does not reap orphans): that is dead.
    [[ $(ps -o stat= -p "$pid" 2>/dev/null) != Z* ]] || return 1
    echo "$pid"
}
stop_daemon() {  # stop_daemon PIDFILE NAME
    local pid i
    pid=$(alive_pid "$1" "$2") || { rm -f "$1"; return 0; }
    log "stopping $2 (pid $pid)"
    kill -TERM "$pid" 2>/dev/null || true
    for i in $(seq 50); do [[ $(ps -o stat= -p "$pid" 2>/dev/null) =~ ^[^Z] ]] || break; sleep 0.2; done
    [[ $(ps -o stat= -p "$pid" 2>/dev/null) =~ ^[^Z] ]] && kill -KILL "$pid" 2>/dev/null || true
    rm -f "$1"
}
munge_ok() { munge -n 2>/dev/null | unmunge >/dev/null 2>&1; }
ctld_up() { timeout 5 scontrol ping 2>/dev/null | grep -q 'is UP'; }
node_state() { timeout 5 sinfo -h -N -n "$NODE" -o '%T' 2>/dev/null | head -1; }   # idle, mixed, down*, drained, ...
node_ready() { [[ $(node_state) =~ ^(idle|mixed|allocated|completing)$ ]]; }

munged_alive() { alive_pid "$MUNGE_RUNDIR/munged.pid" munged >/dev/null; }
# (cheap pid checks first: `munge` and `scontrol` retry for seconds when their daemon is dead)
healthy() {
    munged_alive && alive_pid "$RUNDIR/slurmctld.pid" slurmctld >/dev/null \
        && alive_pid "$RUNDIR/slurmd.pid" slurmd >/dev/null && munge_ok && ctld_up && node_ready
}

print_info() {
    echo "SLURM_CI partition=$PARTITION"
    echo "SLURM_CI node=$NODE"
    echo "SLURM_CI cpus=$CPUS"
    echo "SLURM_CI real_memory_mb=$MEM"
    echo "SLURM_CI conf=$CONF"
    echo "SLURM_CI logs=$CTLD_LOG,$SLURMD_LOG,$MUNGE_LOG"
}

if (( ! config_changed )) && healthy; then
    log "cluster already up (node $NODE $(node_state)); nothing to do"
    print_info
    exit 0
fi

# ---------------------------------------------------------------- daemons
ctld_restarted=0
if ! munged_alive || ! munge_ok; then
    stop_daemon "$MUNGE_RUNDIR/munged.pid" munged
    rm -f "$MUNGE_RUNDIR"/munge.socket.2*
    log "starting munged"
    setsid runuser -u munge -- /usr/sbin/munged </dev/null >>"$LOGDIR/munged.out" 2>&1 9>&- || die "munged failed to start"
    for _ in $(seq 50); do munge_ok && break; sleep 0.1; done
    munge_ok || die "munge does not work after starting munged"
fi

if (( config_changed )); then
    stop_daemon "$RUNDIR/slurmd.pid" slurmd
    stop_daemon "$RUNDIR/slurmctld.pid" slurmctld
fi

if ! alive_pid "$RUNDIR/slurmctld.pid" slurmctld >/dev/null; then
    rm -f "$RUNDIR/slurmctld.pid"
    log "starting slurmctld"
    # -i: ignore unreadable state files (e.g. after a hard kill); daemonises itself.
    setsid /usr/sbin/slurmctld -i </dev/null >>"$LOGDIR/slurmctld.out" 2>&1 9>&- || die "slurmctld failed to start"
    ctld_restarted=1
fi
deadline=$(( $(date +%s) + TIMEOUT ))
until ctld_up; do
    (( $(date +%s) < deadline )) || die "slurmctld did not answer scontrol ping within ${TIMEOUT}s"
    # (the pid file appears only once slurmctld has daemonised)
    [[ ! -e $RUNDIR/slurmctld.pid ]] || alive_pid "$RUNDIR/slurmctld.pid" slurmctld >/dev/null || die "slurmctld died"
    sleep 0.3
done

if ! alive_pid "$RUNDIR/slurmd.pid" slurmd >/dev/null; then
    rm -f "$RUNDIR/slurmd.pid"
    log "starting slurmd"
    setsid /usr/sbin/slurmd </dev/null >>"$LOGDIR/slurmd.out" 2>&1 9>&- || die "slurmd failed to start"
fi

resumed=0
until node_ready; do
    (( $(date +%s) < deadline )) || die "node $NODE not idle within ${TIMEOUT}s (state: $(node_state))"
    [[ ! -e $RUNDIR/slurmd.pid ]] || alive_pid "$RUNDIR/slurmd.pid" slurmd >/dev/null || die "slurmd died"
    st=$(node_state)
    if [[ $st =~ ^(down|drain|drained|draining|fail)$ ]] && (( ! resumed )); then
        # "down" without '*' means slurmd answers but the node was set down (e.g. unexpected reboot).
        log "node $NODE is $st; resuming it"
        scontrol update NodeName="$NODE" State=RESUME 2>/dev/null || true
        resumed=1
    fi
    sleep 0.3
done
log "node $NODE is $(node_state)"
if (( ctld_restarted )); then
    # A hard-killed slurmctld may not have saved the end of our last smoke-test jobs: it then believes
    # they still run and they block CPUs until their time limit. They are ours, cancel them.
    scancel --name "$SMOKE" 2>/dev/null || true
fi

# ---------------------------------------------------------------- smoke test
left=$(( deadline - $(date +%s) )); (( left > 5 )) || left=5
errf=$(mktemp)
out=$(timeout "$left" srun -J "$SMOKE" -N1 -n1 -t 1 -p "$PARTITION" hostname 2>"$errf") \
    || { err=$(cat "$errf"); rm -f "$errf"; die "srun test job failed: $out $err"; }
rm -f "$errf"
[[ $out == "$(hostname)" ]] || die "srun test job printed '$out', expected '$(hostname)'"
# sbatch --wait polls with growing intervals (~10 s here); poll squeue ourselves instead.
tmpd=$(mktemp -d)
jobid=$(cd "$tmpd" && sbatch --parsable -J "$SMOKE" -t 1 -p "$PARTITION" -o "$tmpd/%j.out" --wrap hostname 2>&1) \
    || { rm -rf "$tmpd"; die "sbatch test job failed: $jobid"; }
jobid=${jobid%%;*}
st=
while (( $(date +%s) < deadline )); do
    st=$(squeue -h --states=all -j "$jobid" -o %T 2>/dev/null || true)
    [[ $st =~ ^(PENDING|CONFIGURING|RUNNING|COMPLETING|)$ ]] || break
    sleep 0.2
done
jobout=$(cat "$tmpd/$jobid.out" 2>/dev/null || true); rm -rf "$tmpd"
[[ $st == COMPLETED ]] || die "sbatch test job $jobid ended in state '${st:-?}' (timeout ${TIMEOUT}s?)"
[[ $jobout == "$(hostname)" ]] || die "sbatch test job $jobid wrote '$jobout', expected '$(hostname)'"
log "cluster up: srun and sbatch (job $jobid) ran on $NODE"
print_info
