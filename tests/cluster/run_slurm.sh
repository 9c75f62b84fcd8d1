#!/usr/bin/env bash
# A real SLURM cluster test on this machine: install Debian's slurm-wlm and munge, start munged,
# slurmctld and slurmd as a one-node cluster from a generated minimal slurm.conf, then, as a new
# user would, clone the committed checkout (HEAD of this repository) into WORKDIR, install it
# (tools/install.sh, its own .venv), run the small-config pipeline through workflow/profiles/slurm
# (snakemake-executor-plugin-slurm, in environment.lock), check that the jobs went through sbatch
# and that the tables equal a local run's, then stop only the daemons this script started, by pid.
#
#   nice -n 10 bash tests/cluster/run_slurm.sh [WORKDIR]   (as root; WORKDIR default /tmp/iptm_slurm)
#   LOCAL_RESULTS=<results of a local small run> bash tests/cluster/run_slurm.sh   (no local rerun)
#
# Uncommitted changes are not in the clone: commit first. Everything talks over 127.0.0.1 only.
# No accounting daemon: job status comes from squeue (slurm-status-command: squeue, MinJobAge
# long enough). Prints a summary (install time, jobs submitted, wall time, equality) and exits
# non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/../.."
REPO=$PWD
WORK=${1:-/tmp/iptm_slurm}
mkdir -p "$WORK"
PIDS=()
ETC_CONF=/etc/slurm/slurm.conf
ETC_OURS=0
cleanup() {
  for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  [ "$ETC_OURS" = 1 ] && rm -f "$ETC_CONF"
  return 0
}
trap cleanup EXIT
trap 'exit 130' INT TERM HUP   # a signal runs the EXIT trap too, so the link and daemons go

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi

# munge: a key of our own, a socket of our own
mkdir -p "$WORK/munge" && chmod 700 "$WORK/munge"
[ -f "$WORK/munge/munge.key" ] || { dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1 count=1024 status=none; }
chmod 400 "$WORK/munge/munge.key"
SOCK=$WORK/munge/munge.socket
munged -F --force --key-file="$WORK/munge/munge.key" --socket="$SOCK" \
  --pid-file="$WORK/munge/munged.pid" --log-file="$WORK/munge/munged.log" --seed-file="$WORK/munge/seed" \
  >"$WORK/munge/munged.out" 2>&1 &   # -F logs every credential check to stderr: keep it out of the summary
PIDS+=($!)
for _ in $(seq 50); do [ -S "$SOCK" ] && break; sleep 0.2; done

HOST=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 2048 ))
mkdir -p "$WORK/state" "$WORK/spool" "$WORK/log"
cat > "$WORK/slurm.conf" <<EOF
ClusterName=iptm-test
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCK
CredType=cred/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
MpiDefault=none
ReturnToService=2
MinJobAge=3600
SchedulerType=sched/backfill
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$WORK/slurm.conf
# srun inside a batch job does not see SLURM_CONF: it reads the default path, so link ours there
# for the test's duration (never replacing a real cluster's configuration)
# a link left by an earlier run of this script that died uncleanly (SIGKILL, a closed session):
# its controller is gone, and every Snakemake start would wait 9 s on scontrol; remove it
if [ -L "$ETC_CONF" ]; then
  old_pid=$(cat "$(dirname "$(readlink "$ETC_CONF")")/slurmctld.pid" 2>/dev/null || true)
  if [ -z "$old_pid" ] || ! kill -0 "$old_pid" 2>/dev/null; then
    echo "removing stale $ETC_CONF -> $(readlink "$ETC_CONF") (its slurmctld is not running)"
    rm -f "$ETC_CONF"
  fi
fi
if [ -e "$ETC_CONF" ] && [ "$(readlink -f "$ETC_CONF")" != "$SLURM_CONF" ]; then
  echo "$ETC_CONF exists (a real SLURM installation?): not touching it"; exit 1
fi
mkdir -p /etc/slurm && ln -sfn "$SLURM_CONF" "$ETC_CONF" && ETC_OURS=1
slurmctld -D -f "$SLURM_CONF" >"$WORK/log/slurmctld.out" 2>&1 &
PIDS+=($!)
sleep 2
slurmd -D -f "$SLURM_CONF" >"$WORK/log/slurmd.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 60); do
  state=$(sinfo -h -N -o '%T' 2>/dev/null | head -1 || true)
  [ "$state" = "idle" ] && break
  sleep 1
done
[ "$state" = "idle" ] || { echo "node did not come up (state '$state')"; tail -20 "$WORK/log/"*.log; exit 1; }
echo "one-node cluster up: $(sinfo -h -o '%P %D %c CPUs %m MB %T')"

# a fresh clone of the committed HEAD, installed into its own .venv as the README says
SHA=$(git -C "$REPO" rev-parse HEAD)
rm -rf "$WORK/iptm"
git clone -q --no-hardlinks "$REPO" "$WORK/iptm" && git -C "$WORK/iptm" checkout -q --detach "$SHA"
t0=$(date +%s)
(cd "$WORK/iptm" && bash tools/install.sh) >"$WORK/install.log" 2>&1 || { tail -30 "$WORK/install.log"; exit 1; }
install_s=$(( $(date +%s) - t0 ))
echo "fresh clone of $SHA installed in ${install_s} s"
SMK=$WORK/iptm/.venv/bin/snakemake
PY=$WORK/iptm/.venv/bin/python
OV='overrides=["traffic=small"]'
cd "$WORK/iptm"
start=$(date +%s)
"$SMK" all --profile workflow/profiles/slurm --slurm-no-account \
  --default-resources slurm_partition=debug runtime=30 mem_mb=2000 cpus_per_task=1 \
  --slurm-status-command squeue --jobs 2 --config results_dir=results_slurm "$OV" >"$WORK/snakemake_slurm.log" 2>&1 \
  || { tail -60 "$WORK/snakemake_slurm.log"; exit 1; }
wall=$(( $(date +%s) - start ))
n_sbatch=$(grep -c "Job .* has been submitted with SLURM jobid" "$WORK/snakemake_slurm.log" || true)
n_jobs=$(grep -oE "^total +[0-9]+" "$WORK/snakemake_slurm.log" | head -1 | awk '{print $2}')
echo "slurm run: $n_sbatch sbatch submissions for $n_jobs jobs, wall ${wall} s"
squeue -h | wc -l | xargs echo "jobs still queued:"

# the same pipeline locally (or LOCAL_RESULTS=<folder of a local small run>), then the tables
# must agree (timing columns aside)
LOCAL=${LOCAL_RESULTS:-$WORK/iptm/results_local}
if [ -z "${LOCAL_RESULTS:-}" ]; then
  lstart=$(date +%s)
  "$SMK" -j2 all --config results_dir=results_local "$OV" >"$WORK/snakemake_local.log" 2>&1 \
    || { tail -60 "$WORK/snakemake_local.log"; exit 1; }
  echo "local run (-j2): wall $(( $(date +%s) - lstart )) s"
fi
"$PY" - "$WORK/iptm/results_slurm" "$LOCAL" <<'EOF'
import sys
from pathlib import Path

import pandas as pd

from iptm.report.tables import TIMING_COLUMNS

# columns and rows that measure the machine (solve and wall times, the R12 solve-time claim)
SKIP = {*TIMING_COLUMNS, "sim_wall_s", "plan_wall_s"}
a, b = map(Path, sys.argv[1:3])
for t in ("summary.csv", "claims.csv", "verdicts.csv", "eco_comparison.csv", "catalyst_validation.csv",
          "optimum_gap.csv", "plant_calibration.csv"):
    x, y = (pd.read_csv(r / "tables" / t) for r in (a, b))
    key = next((k for k in ("claim", "item") if k in x.columns), None)
    if key:
        x, y = (df[df[key] != "R12"].reset_index(drop=True) for df in (x, y))
    cols = [c for c in x.columns if c not in SKIP]
    pd.testing.assert_frame_equal(x[cols], y[cols], check_exact=True)
    print(f"equal: tables/{t} ({len(x)} rows)")
EOF
[ "$n_sbatch" -gt 0 ] || { echo "no job went through sbatch"; exit 1; }
echo "SLURM cluster test passed: commit $SHA, install ${install_s} s, $n_sbatch sbatch jobs for $n_jobs jobs, wall ${wall} s, tables equal to the local run (load at the end: $(cut -d' ' -f1-3 /proc/loadavg))"
