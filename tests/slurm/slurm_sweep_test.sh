#!/usr/bin/env bash
# `silbench sweep --slurm` against a real Slurm: starts a private single-node cluster
# (munged, slurmctld and slurmd on this machine, on their own socket, ports and state folder),
# then
#   1. sweeps tests/data/sweeps/slurm.yaml locally and through --slurm --wait: results.csv,
#      regression.json and MANIFEST.sha256 must be byte-identical;
#   2. submits it again into a new folder, cancels an array task with scancel while it runs:
#      the merge job must name its cells and the CANCELLED state and write no report; the same
#      command again must submit only the missing cells and end with the local sweep's bytes;
#   3. calibrates tests/data/sweeps/tiny_calibrate.yaml locally and through --slurm --wait
#      (recordings on the array, the fit after it): the same fit.json and calibrated.yaml;
# and stops every daemon it started, whatever happens. Skips (exit 77, saying why) where Slurm
# or munge is not installed (Debian: apt-get install slurm-wlm munge) or it is not run as root;
# fails instead where SILBENCH_REQUIRE_SLURM is set.
#
# Usage: slurm_sweep_test.sh SILBENCH SOURCE_DIR WORK_DIR
set -euo pipefail
silbench=$1
src=$2
work=$3
exp=$src/tests/data/sweeps/slurm.yaml

# SILBENCH_REQUIRE_SLURM=1 (CI, which installs Slurm) turns a skip into a failure.
skip() {
  if [ -n "${SILBENCH_REQUIRE_SLURM:-}" ]; then
    echo "FAILED: SILBENCH_REQUIRE_SLURM is set, but: $*"
    exit 1
  fi
  echo "SKIPPED: $*"
  exit 77
}
for p in sbatch squeue scancel scontrol sinfo slurmctld slurmd munged; do
  command -v "$p" >/dev/null || skip "$p is not on PATH (Debian: apt-get install slurm-wlm munge)"
done
[ "$(id -u)" = 0 ] || skip "starting slurmctld and slurmd needs root"

rm -rf "$work"
mkdir -p -m 700 "$work"
state=$work/cluster
mkdir -p -m 700 "$state" "$state/spool" "$state/save"
host=$(hostname -s)
cpus=$(($(nproc) < 2 ? $(nproc) : 2))

log() { echo "slurm test: $*"; }
fail() {
  echo "FAILED: $*"
  for f in "$state"/*.log; do
    echo "---- $f (last lines)"
    tail -n 20 "$f" || true
  done
  exit 1
}

# Every daemon this test started is stopped on the way out, even after a failure.
cleanup() {
  set +e
  if [ -f "$state/slurm.conf" ]; then
    SLURM_CONF=$state/slurm.conf scontrol shutdown >/dev/null 2>&1
  fi
  for pidfile in "$state/slurmd.pid" "$state/slurmctld.pid" "$state/munged.pid"; do
    [ -f "$pidfile" ] || continue
    pid=$(cat "$pidfile")
    for _ in $(seq 50); do
      kill -0 "$pid" 2>/dev/null || break
      kill "$pid" 2>/dev/null
      sleep 0.1
    done
    kill -9 "$pid" 2>/dev/null
  done
}
trap cleanup EXIT

# Two free TCP ports for slurmctld and slurmd.
free_port() {
  local p
  for p in $(seq "$1" $(($1 + 200))); do
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
      echo "$p"
      return
    fi
  done
  fail "no free port from $1"
}
ctld_port=$(free_port 26817)
slurmd_port=$(free_port $((ctld_port + 1)))

# munged on its own key and socket (a munged of the machine, if any, is left alone).
dd if=/dev/urandom of="$state/munge.key" bs=1024 count=1 status=none
chmod 400 "$state/munge.key"
munged --force --socket="$state/munge.socket" --key-file="$state/munge.key" \
  --pid-file="$state/munged.pid" --log-file="$state/munged.log" \
  --seed-file="$state/munged.seed" || fail "munged did not start"

cat >"$state/slurm.conf" <<EOF
ClusterName=silbenchtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$state/munge.socket
CredType=cred/munge
StateSaveLocation=$state/save
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/slurmctld.log
SlurmdLogFile=$state/slurmd.log
SlurmdParameters=config_overrides
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
KillWait=5
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$state/slurm.conf
slurmctld || fail "slurmctld did not start"
slurmd || fail "slurmd did not start"
for _ in $(seq 120); do
  [ "$(sinfo -h -o %T 2>/dev/null)" = idle ] && break
  sleep 0.5
done
[ "$(sinfo -h -o %T)" = idle ] || fail "the node did not come up: $(sinfo 2>&1)"
log "cluster up: $host, $cpus CPUs, slurmctld on port $ctld_port"

same_results() {  # folder folder
  for f in results.csv regression.json MANIFEST.sha256; do
    cmp "$1/$f" "$2/$f" || fail "$f of $2 differs from $1's"
  done
}

# 1. Local and Slurm sweeps give the same bytes.
"$silbench" sweep "$exp" --out "$work/local" --jobs "$cpus" >"$work/local.log" 2>&1 ||
  fail "local sweep: $(cat "$work/local.log")"
"$silbench" sweep "$exp" --out "$work/cluster_run" --slurm --wait \
  --slurm-opt time=00:10:00 --slurm-opt partition=debug >"$work/cluster_run.log" 2>&1 ||
  fail "--slurm --wait exited $?: $(cat "$work/cluster_run.log")"
grep -q "submitted 4 of 4 cells as array job" "$work/cluster_run.log" ||
  fail "unexpected output: $(cat "$work/cluster_run.log")"
same_results "$work/local" "$work/cluster_run"
log "--slurm gives the local sweep's results.csv, regression.json and MANIFEST.sha256"

# 2. A task cancelled mid-run; the merge names its cells; the same command again finishes it.
killed=$work/cancelled
submit=("$silbench" sweep "$exp" --out "$killed" --slurm --array-size 2)
"${submit[@]}" >"$work/submit1.log" 2>&1 || fail "submission: $(cat "$work/submit1.log")"
array=$(sed -n 's/.* as array job \([0-9]*\) .*/\1/p' "$work/submit1.log")
merge=$(sed -n 's/.* and merge job \([0-9]*\) .*/\1/p' "$work/submit1.log")
[ -n "$array" ] && [ -n "$merge" ] || fail "no job ids in: $(cat "$work/submit1.log")"
task_log=$killed/slurm/submit-1/task-0.out
for _ in $(seq 600); do
  grep -q "^sweep slurm: " "$task_log" 2>/dev/null && break
  sleep 0.1
done
grep -q "^sweep slurm: " "$task_log" || fail "array task 0 did not start its sweep"
sleep 1
[ "$(squeue -h -j "${array}_0" -o %T)" = RUNNING ] || fail "array task 0 was not running any more"
scancel "${array}_0"
log "cancelled array task ${array}_0 while it ran"
for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$array,$merge" 2>/dev/null)" ] && break
  sleep 0.2
done
merge_log=$killed/slurm/submit-1/merge.out
grep -q "is missing: array task 0 (job ${array}_0): CANCELLED" "$merge_log" ||
  fail "the merge did not report the cancelled task: $(cat "$merge_log")"
[ ! -e "$killed/report.html" ] || fail "a report was written with cells missing"
missing=$(grep -c "is missing" "$merge_log")
scontrol -o show job "$merge" | grep -q "JobState=FAILED" || fail "the merge job did not fail"
log "the merge named $missing missing cell(s) with CANCELLED and failed"

"${submit[@]}" --wait >"$work/submit2.log" 2>&1 || fail "resubmission: $(cat "$work/submit2.log")"
grep -q "submitted $missing of 4 cells" "$work/submit2.log" ||
  fail "the resubmission did not submit exactly the $missing missing cells: $(cat "$work/submit2.log")"
same_results "$work/local" "$killed"
log "resubmitting only the missing cells gives the uninterrupted sweep's bytes"

# Submitting a finished sweep submits nothing.
"${submit[@]}" >"$work/submit3.log" 2>&1 || fail "third submission: $(cat "$work/submit3.log")"
grep -q "nothing to submit" "$work/submit3.log" || fail "$(cat "$work/submit3.log")"

# 3. calibrate --slurm: the array records the cells, the fit job fits after it; same bytes.
cat >"$work/reference.csv" <<EOF
d_cm,v_mps,triggered,total,ptrig_pct,err_cm,t_ms
7,0.3,4,4,100,0.5,17
7,0.9,4,4,100,0.6,7
10,0.3,4,4,100,0.8,27
10,0.9,4,4,100,0.9,10
EOF
calibrate=("$silbench" calibrate "$src/tests/data/sweeps/tiny_calibrate.yaml"
  --reference "$work/reference.csv" --fit perception.detector.error_model.bias_x
  --max-evals 20 --bootstrap 1)
"${calibrate[@]}" --out "$work/cal_local" >"$work/cal_local.log" 2>&1 ||
  fail "local calibration: $(cat "$work/cal_local.log")"
"${calibrate[@]}" --out "$work/cal_cluster" --slurm --wait --array-size 2 \
  >"$work/cal_cluster.log" 2>&1 || fail "calibrate --slurm --wait: $(cat "$work/cal_cluster.log")"
grep -q "submitted 4 of 4 cells as array job" "$work/cal_cluster.log" ||
  fail "unexpected output: $(cat "$work/cal_cluster.log")"
for f in fit.json calibrated.yaml cells.csv loo.csv; do
  cmp "$work/cal_local/$f" "$work/cal_cluster/$f" || fail "calibrate --slurm: $f differs"
done
log "calibrate --slurm gives the local calibration's fit.json, calibrated.yaml, cells.csv, loo.csv"
log "passed"
cleanup
trap - EXIT
rm -rf "$work"
