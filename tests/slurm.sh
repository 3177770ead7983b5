#!/usr/bin/env bash
# Real Slurm test: a single-node Slurm cluster on 127.0.0.1 runs
# campaigns/ci-smoke.toml as a 4-task job array, `crosswind merge` joins the
# shards, and the merged table must equal the single-process run byte for
# byte. Needs root on Debian (installs slurm-wlm and munge with apt-get).
# Stops the daemons it started, by PID. Fails loudly if Slurm cannot be had.
#
# Usage: tests/slurm.sh PATH/TO/crosswind
set -euo pipefail
BIN="$(realpath "${1:?usage: tests/slurm.sh PATH/TO/crosswind}")"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
WORK="$(mktemp -d /tmp/crosswind-slurm.XXXXXX)"
chmod 755 "$WORK"
STARTED_PIDS=()

fail() { echo "SLURM TEST FAILED: $*" >&2; exit 1; }

cleanup() {
    # Only the daemons this script started: their PIDs were read from the
    # pid files right after each one started (none was running before).
    for pid in "${STARTED_PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
    rm -rf "$WORK"
}
trap cleanup EXIT

# started PIDFILE NAME: remember the PID of a daemon this script just started
# (it daemonises, so its PID is known only from its pid file).
started() {
    local pid=""
    for _ in $(seq 50); do
        pid="$(cat "$1" 2>/dev/null || true)"
        if [ -n "$pid" ] && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$2" ]; then
            STARTED_PIDS+=("$pid")
            return
        fi
        sleep 0.1
    done
    fail "$2 started but $1 names no running $2"
}

[ "$(id -u)" = 0 ] || fail "must run as root (it installs and starts slurm-wlm and munge)"

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
    echo "== installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq || fail "apt-get update failed"
    apt-get install -y -qq slurm-wlm munge >/dev/null || fail "cannot install slurm-wlm and munge with apt-get"
fi

HOST="$(hostname -s)"
echo "== configuring a single-node cluster on $HOST (127.0.0.1)"
mkdir -p /etc/slurm /var/lib/slurm/slurmd /var/lib/slurm/slurmctld /var/log/slurm /run/munge
chown slurm: /var/lib/slurm/slurmd /var/lib/slurm/slurmctld /var/log/slurm 2>/dev/null || true
chown munge: /run/munge
[ -f /etc/munge/munge.key ] || { mungekey -c -f 2>/dev/null || /usr/sbin/create-munge-key -f; }
chown munge: /etc/munge/munge.key; chmod 400 /etc/munge/munge.key
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=crosswindtest
SlurmctldHost=$HOST
SlurmUser=slurm
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
ReturnToService=2
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmdSpoolDir=/var/lib/slurm/slurmd
StateSaveLocation=/var/lib/slurm/slurmctld
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MaxArraySize=10001
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF

echo "== starting munged, slurmctld, slurmd"
if pgrep -x munged >/dev/null; then
    echo "munged is already running; using it"
else
    runuser -u munge -- /usr/sbin/munged || fail "munged did not start"
    started /run/munge/munged.pid munged
fi
for daemon in slurmctld slurmd; do
    if pgrep -x "$daemon" >/dev/null; then
        fail "$daemon is already running; stop it first (this test starts its own cluster)"
    fi
done
munge -n | unmunge >/dev/null || fail "munge authentication does not work"
/usr/sbin/slurmctld || fail "slurmctld did not start (see /var/log/slurm/slurmctld.log)"
started /run/slurmctld.pid slurmctld
/usr/sbin/slurmd -N "$HOST" || fail "slurmd did not start (see /var/log/slurm/slurmd.log)"
started /run/slurmd.pid slurmd
for _ in $(seq 60); do sinfo -h -o %T 2>/dev/null | grep -qE 'idle|mix' && break; sleep 1; done
scontrol update nodename="$HOST" state=resume 2>/dev/null || true
sinfo -h -o %T | grep -qE 'idle|mix' || fail "the node never became idle: $(sinfo 2>&1)"

echo "== single-process reference run"
"$BIN" run "$ROOT/campaigns/ci-smoke.toml" --out "$WORK/single" --no-progress

echo "== 4-task job array"
mkdir -p "$WORK/logs"
sbatch --wait --array=0-3 --output="$WORK/logs/%A_%a.out" \
    --export=ALL,CROSSWIND_BIN="$BIN",CROSSWIND_CAMPAIGN="$ROOT/campaigns/ci-smoke.toml",CROSSWIND_OUT="$WORK/sharded" \
    "$ROOT/campaigns/slurm/run-array.sh" || { cat "$WORK"/logs/* >&2 || true; fail "the job array failed"; }
for k in 0 1 2 3; do
    [ -f "$WORK/sharded/shard=$k/part.parquet" ] || { cat "$WORK"/logs/* >&2; fail "shard $k wrote nothing"; }
done

echo "== merge and compare"
"$BIN" merge "$WORK/sharded"
cmp "$WORK/single/trials.parquet" "$WORK/sharded/trials.parquet" || fail "merged trials.parquet differs from the single-process run"
cmp "$WORK/single/summary.parquet" "$WORK/sharded/summary.parquet" || fail "merged summary.parquet differs from the single-process run"
echo "SLURM TEST PASSED: 4 array tasks merged = single-process run, byte for byte"
