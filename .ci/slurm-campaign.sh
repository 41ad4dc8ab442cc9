#!/usr/bin/env bash
# A real Slurm for `eomgen campaign --slurm` (issue 15): brings up a private
# single-node Slurm (munge + slurmctld + slurmd on localhost, own ports, own
# state directory), submits the generated array job and its merge job with
# sbatch, waits (bounded), and checks that the merged runs.csv is byte for
# byte the runs.csv of the same campaign run locally.
#
# Installs Debian's slurm-wlm and munge when they are missing and apt-get is
# usable (root); where they cannot be installed or the daemons cannot start
# it prints a notice and exits 0 (skipped, not failed).
#
# Usage: .ci/slurm-campaign.sh [path/to/eomgen]  (default: builds target/debug/eomgen)
set -euo pipefail
cd "$(dirname "$0")/.."

skip() {
    echo "slurm-campaign: SKIPPED: $*" >&2
    exit 0
}

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        (apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends slurm-wlm munge) \
            >/tmp/slurm-campaign-apt.log 2>&1 || skip "cannot install slurm-wlm and munge (see /tmp/slurm-campaign-apt.log)"
    else
        skip "slurm-wlm and munge are not installed and cannot be installed here (not root or no apt-get)"
    fi
fi
[ "$(id -u)" = 0 ] || skip "a private slurmd needs root"

EOMGEN=${1:-}
if [ -z "$EOMGEN" ]; then
    cargo build -p eomgen --bin eomgen
    EOMGEN="${CARGO_TARGET_DIR:-$PWD/target}/debug/eomgen"
fi
EOMGEN=$(realpath "$EOMGEN")

WORK=$(mktemp -d /tmp/slurm-campaign.XXXXXX)
chmod 755 "$WORK"
PIDS=()
cleanup() {
    scontrol shutdown >/dev/null 2>&1 || true
    for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
    wait 2>/dev/null || true
}
trap cleanup EXIT

# --- munge: own key, socket and files ------------------------------------------
mkdir -p "$WORK/munge"
chmod 700 "$WORK/munge"
dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$WORK/munge/munge.key"
SOCKET="$WORK/munge/munge.socket"
munged --force --key-file="$WORK/munge/munge.key" --socket="$SOCKET" \
    --pid-file="$WORK/munge/munged.pid" --log-file="$WORK/munge/munged.log" \
    --seed-file="$WORK/munge/munged.seed" || skip "munged does not start (see $WORK/munge/munged.log)"
PIDS+=("$(cat "$WORK/munge/munged.pid")")

# --- slurm: one node, localhost, no cgroups ---------------------------------------
CPUS=$(nproc)
mkdir -p "$WORK/state" "$WORK/spool" "$WORK/log"
export SLURM_CONF="$WORK/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=eomgen-ci
SlurmctldHost=localhost
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCKET
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SwitchType=switch/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
NodeName=localhost NodeHostname=localhost NodeAddr=127.0.0.1 CPUs=$CPUS State=UNKNOWN
PartitionName=ci Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -i -f "$SLURM_CONF" || skip "slurmctld does not start (see $WORK/log/slurmctld.log)"
slurmd -f "$SLURM_CONF" -N localhost || skip "slurmd does not start (see $WORK/log/slurmd.log)"
sleep 1
PIDS+=("$(cat "$WORK/slurmctld.pid")" "$(cat "$WORK/slurmd.pid")")

up=""
for _ in $(seq 60); do
    if sinfo -h -N -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then up=1; break; fi
    sleep 1
done
[ -n "$up" ] || skip "the node never became idle: $(sinfo -N 2>&1 | tail -1) (logs in $WORK/log)"

# --- the campaign: 64 runs, 4 shards ---------------------------------------------
cat >"$WORK/campaign.toml" <<EOF
model = "$PWD/models/satellite_three_wheels.toml"
runs = 64
seed = 7
duration = 5.0
output_interval = 0.5
[[dispersions]]
path = "bus.mass"
normal = { mean = 500.0, std = 10.0 }
[[dispersions]]
path = "initial.wheel_x.rate"
uniform = { low = 15.0, high = 25.0 }
[[dispersions]]
path = "initial.base.orientation"
attitude = { std_deg = 2.0 }
EOF

"$EOMGEN" campaign "$WORK/campaign.toml" -o "$WORK/local" --quiet
"$EOMGEN" campaign "$WORK/campaign.toml" -o "$WORK/cluster" --slurm --shards 4
grep -q '^#SBATCH --array=1-4' "$WORK/cluster/campaign.sbatch"
grep -q 'dependency=afterok' "$WORK/cluster/submit.sh"
bash "$WORK/cluster/submit.sh"

done_=""
for _ in $(seq 300); do
    if [ -f "$WORK/cluster/runs.csv" ] && [ -z "$(squeue -h 2>/dev/null)" ]; then done_=1; break; fi
    sleep 1
done
if [ -z "$done_" ]; then
    squeue || true
    tail -n 30 "$WORK"/log/*.log "$WORK"/cluster/slurm/* 2>/dev/null || true
    echo "slurm-campaign: FAILED: the array job and its merge did not finish within 300 s" >&2
    exit 1
fi
if ! cmp "$WORK/local/runs.csv" "$WORK/cluster/runs.csv"; then
    diff "$WORK/local/runs.csv" "$WORK/cluster/runs.csv" | head -20
    echo "slurm-campaign: FAILED: the Slurm array job's runs.csv differs from the local run's" >&2
    exit 1
fi
echo "slurm-campaign: OK: 64 runs as a 4-task Slurm array job + merge equal the local run ($(wc -l <"$WORK/local/runs.csv") lines)"
rm -rf "$WORK"
