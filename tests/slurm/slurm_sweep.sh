#!/usr/bin/env bash
# `baustelle sweep --runner slurm` against a real Slurm (`make slurm-test`, after `make test` in
# .ci/run): starts munged, slurmctld and slurmd for this machine alone in a temporary folder (no
# cgroups: proctrack/linuxproc, task/none; one node with this machine's CPUs), submits a 4-run
# sweep of a small wall, waits for it (bounded), and checks that `sweep status` says 4 done, that
# `sweep collect` finds 4 complete verified plans and writes the Table I figure, and that the same
# spec through `--runner parallel` and `--runner local` gives the same plans, timings aside
# (scripts/same-plan.py) in run folders of the same files. Installs nothing: the packages come
# from scripts/install-deps.sh. Runs as root (the daemons' user). Every wait is bounded; the
# daemons are killed on exit.
# Usage: tests/slurm/slurm_sweep.sh BAUSTELLE_BINARY
set -euo pipefail
BIN=$(realpath "$1")
SRC=$(cd "$(dirname "$0")/../.." && pwd)
# Timeouts (s): the whole sweep takes seconds; these only stop a broken setup from hanging CI.
DAEMON_TIMEOUT=${DAEMON_TIMEOUT:-30}
SWEEP_TIMEOUT=${SWEEP_TIMEOUT:-120}

fail() {
  echo "slurm-test: FAIL: $*" >&2
  exit 1
}
for tool in munged slurmctld slurmd sbatch squeue scancel sinfo scontrol parallel jq python3; do
  command -v "$tool" >/dev/null || fail "$tool is missing: run scripts/install-deps.sh (make deps)"
done
[[ $(id -u) -eq 0 ]] || fail "run as root: slurmd starts the jobs as their users"

T=$(mktemp -d /tmp/baustelle-slurm.XXXXXX)
chmod 700 "$T"
pids=()
job=
job_gone() { [[ -z $(timeout 5 squeue -h -j "$job" -o %i 2>/dev/null) ]]; }
cleanup() {
  local rc=$?
  # A job still running (a failed check) is cancelled first: its steps are not the daemons'
  # children.
  if [[ -n $job ]]; then
    timeout 10 scancel "$job" 2>/dev/null || true
    for _ in $(seq 50); do job_gone && break; sleep 0.2; done
  fi
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if ((rc != 0)); then
    for log in "$T"/*.log; do [[ -f $log ]] && { echo "--- $log"; tail -20 "$log"; }; done
  fi
  rm -rf "$T"
  exit $rc
}
trap cleanup EXIT

# wait_for SECONDS WHAT COMMAND...: runs COMMAND every 0.2 s until it succeeds; fails after SECONDS.
wait_for() {
  local seconds=$1 what=$2 deadline
  shift 2
  deadline=$((SECONDS + seconds))
  until "$@" >/dev/null 2>&1; do
    ((SECONDS < deadline)) || fail "no $what after $seconds s"
    sleep 0.2
  done
}

# munge: a fresh key, its socket in the temporary folder.
mkdir -p "$T/munge" "$T/state" "$T/spool"
head -c 1024 /dev/urandom >"$T/munge/munge.key"
chmod 400 "$T/munge/munge.key"
munged --foreground --force --socket="$T/munge/munge.socket" --key-file="$T/munge/munge.key" \
  --pid-file="$T/munge/munged.pid" --seed-file="$T/munge/munged.seed" \
  --log-file="$T/munged.log" >"$T/munged.out.log" 2>&1 &
pids+=($!)
wait_for "$DAEMON_TIMEOUT" "munge socket" test -S "$T/munge/munge.socket"

# Slurm: this machine as controller and its only node; ports from this process's id, so that a
# Slurm of the machine or of another test does not answer.
node=$(hostname -s)
port=$((20000 + $$ % 20000))
cpus=$(nproc)
cat >"$T/slurm.conf" <<EOF
ClusterName=baustelle-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$T/munge/munge.socket
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
SchedulerType=sched/builtin
SchedulerParameters=sched_interval=1
MaxArraySize=1001
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$T/slurm.conf
slurmctld -D -i -f "$T/slurm.conf" >"$T/slurmctld.out.log" 2>&1 &
pids+=($!)
wait_for "$DAEMON_TIMEOUT" "slurmctld answer" scontrol ping
slurmd -D -N "$node" -f "$T/slurm.conf" >"$T/slurmd.out.log" 2>&1 &
pids+=($!)
node_idle() { [[ $(sinfo -h -n "$node" -o %t) == idle ]]; }
wait_for "$DAEMON_TIMEOUT" "idle node $node" node_idle

# The sweep: a wall of two bricks, seeds 1 to 4 (each run plans and verifies in under a second).
printf 'generate wall bricks=2 courses=1\nseed: 1 2 3 4\n' >"$T/wall.spec"
"$BIN" sweep "$T/wall.spec" --out "$T/slurm" --runner slurm --jobs "$cpus" | tee "$T/submit.txt"
job=$(sed -n 's/^sweep: submitted job \([0-9]*\):.*/\1/p' "$T/submit.txt")
[[ -n $job ]] || fail "no job id in the sweep's output"
wait_for "$SWEEP_TIMEOUT" "end of job $job" job_gone
"$BIN" sweep status "$T/slurm" --json >"$T/status.json"
jq -e '.format == "baustelle-sweep-status" and .total == 4 and .counts.done == 4' \
  "$T/status.json" >/dev/null || fail "status: $(cat "$T/status.json"; cat "$T"/slurm/slurm/logs/*)"
"$BIN" sweep collect "$T/slurm" --json "$T/table.json" >/dev/null
jq -e '(.runs | length) == 4 and all(.runs[]; .complete and .verified)' "$T/table.json" \
  >/dev/null || fail "collect: $(cat "$T/table.json")"
grep -q "<svg" "$T/slurm/table1.svg" || fail "no Table I figure $T/slurm/table1.svg"
logs=$(ls "$T/slurm/slurm/logs" | grep -c "^${job}_[0-3]\.out$" || true)
[[ $logs -eq 4 ]] || fail "expected 4 task logs ${job}_0..3.out, got: $(ls "$T/slurm/slurm/logs")"

# The same spec through GNU parallel and the local runner: the same plans.
"$BIN" sweep "$T/wall.spec" --out "$T/parallel" --runner parallel --jobs "$cpus" >/dev/null
[[ -s $T/parallel/parallel/joblog ]] || fail "no GNU parallel job log"
"$BIN" sweep "$T/wall.spec" --out "$T/local" --runner local --jobs "$cpus" >/dev/null
files() { (cd "$1/runs" && find . -type f | sort); }
for other in parallel local; do
  [[ $(files "$T/slurm") == $(files "$T/$other") ]] ||
    fail "the slurm and $other runners' run folders hold other files"
done
for dir in "$T"/slurm/runs/*; do
  id=$(basename "$dir")
  for other in parallel local; do
    python3 "$SRC/scripts/same-plan.py" "$dir/plan.json" "$T/$other/runs/$id/plan.json" \
      >/dev/null || fail "run $id: the slurm and $other runners' plans differ"
  done
done
echo "slurm-test: 4 runs through Slurm (job $job) done and verified; parallel and local runners give the same plans"
