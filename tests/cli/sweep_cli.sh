#!/usr/bin/env bash
# `baustelle sweep` (issue 17): spec errors name their line; a sweep of a tiny wall (two bricks,
# seeds 1 and 2) plans and verifies each run with the local runner; run again it skips them; a run
# left unfinished (as a killed sweep leaves it: no run.json, a started marker, a stale plan) is the
# only one run again, by the local and by the GNU parallel runner; the parallel runner gives the
# local runner's plans; the Slurm runner's --no-submit script (array size, %K, logs, the task
# list); `sweep status` of a partly done sweep; `sweep collect` gathers the table as CSV and JSON
# and writes the Table I figure. tests/slurm/slurm_sweep.sh runs the Slurm runner for real.
source "$(dirname "$0")/common.bash"

printf 'generate wall bricks=2 courses=1\nseed: 1 2\nn-mx: 2\n' >"$TMP/typo.spec"
expect_exit 2 "typo.spec: line 3: 'n-mx' is not a flag of baustelle plan" -- \
  "$BIN" sweep "$TMP/typo.spec" --out "$TMP/x"
printf '# a comment\ngenerate wall bricks=2 courses=1\n\npsi: neighbors sideways\n' >"$TMP/psi.spec"
expect_exit 2 "psi.spec: line 4: --psi" -- "$BIN" sweep "$TMP/psi.spec" --out "$TMP/x"
printf 'generate wall bricks=2 courses=1\nn-max: 0.5\n' >"$TMP/nmax.spec"
expect_exit 2 "nmax.spec: line 2: --n-max: '0.5' is not a whole number" -- \
  "$BIN" sweep "$TMP/nmax.spec" --out "$TMP/x"
printf 'seed: 1\nseed: 2\n' >"$TMP/twice.spec"
expect_exit 2 "twice.spec: line 2: seed is given twice" -- "$BIN" sweep "$TMP/twice.spec" --out "$TMP/x"
printf 'seed: 1\n' >"$TMP/nodesign.spec"
expect_exit 2 "nodesign.spec: no design" -- "$BIN" sweep "$TMP/nodesign.spec" --out "$TMP/x"
printf 'generate wall bricks=2 courses=1\nout: a.json\n' >"$TMP/out.spec"
expect_exit 2 "out.spec: line 2: --out is the sweep's" -- "$BIN" sweep "$TMP/out.spec" --out "$TMP/x"

printf 'generate wall bricks=2 courses=1\nseed: 1 2\n' >"$TMP/wall.spec"
expect_exit 0 "2 runs, 0 done before, 2 to run" -- "$BIN" sweep "$TMP/wall.spec" --out "$TMP/s" --jobs 2
[[ $(ls "$TMP/s/runs" | wc -l) -eq 2 ]] || fail "expected 2 run folders"
expect_exit 0 "2 runs, 2 done before, 0 to run" -- "$BIN" sweep "$TMP/wall.spec" --out "$TMP/s"
first=$(ls "$TMP/s/runs" | head -1)
cp "$TMP/s/runs/$first/plan.json" "$TMP/first.json"
rm "$TMP/s/runs/$first/run.json"
expect_exit 0 "2 runs, 1 done before, 1 to run" -- "$BIN" sweep "$TMP/wall.spec" --out "$TMP/s"
python3 "$SRC/scripts/same-plan.py" "$TMP/first.json" "$TMP/s/runs/$first/plan.json" >/dev/null ||
  fail "the run again is not the same plan"

# A killed run: a started marker from a process that is gone and a partial output; only it runs.
echo '{"format": "baustelle-sweep-started", "version": 1, "machine": "elsewhere", "pid": 1}' \
  >"$TMP/s/runs/$first/started"
rm "$TMP/s/runs/$first/run.json"
expect_exit 0 "2 runs, 1 done before, 1 to run" -- "$BIN" sweep "$TMP/wall.spec" --out "$TMP/s"
python3 "$SRC/scripts/same-plan.py" "$TMP/first.json" "$TMP/s/runs/$first/plan.json" >/dev/null ||
  fail "the run after a killed run is not the same plan"

# A sweep killed for real (its process group, once a run has finished): run again, it runs exactly
# the runs without run.json, leaves the finished ones untouched, and ends with all four verified.
# (However far the sweep got before the kill, the checks hold; the wait is bounded.)
printf 'generate wall bricks=2 courses=1\nseed: 5 6 7 8\n' >"$TMP/kill.spec"
setsid "$BIN" sweep "$TMP/kill.spec" --out "$TMP/k" >/dev/null 2>&1 &
sweep_pid=$!
for _ in $(seq 300); do
  compgen -G "$TMP/k/runs/*/run.json" >/dev/null && break
  sleep 0.1
done
kill -- -"$sweep_pid" 2>/dev/null
wait "$sweep_pid" 2>/dev/null
done_before=$(compgen -G "$TMP/k/runs/*/run.json" | wc -l)
((done_before >= 1)) || fail "no run of the sweep to kill finished in 30 s"
stat -c '%n %y' "$TMP"/k/runs/*/run.json >"$TMP/k.before"
expect_exit 0 "4 runs, $done_before done before, $((4 - done_before)) to run" -- \
  "$BIN" sweep "$TMP/kill.spec" --out "$TMP/k"
while read -r file _; do
  grep -qxF "$(stat -c '%n %y' "$file")" "$TMP/k.before" || fail "$file was written again"
done <"$TMP/k.before"
expect_exit 0 "4 runs: 4 done, 0 running, 0 failed, 0 pending" -- "$BIN" sweep status "$TMP/k"

# GNU parallel: the same run folders, the same plans; resumed, it runs only the missing run.
expect_exit 0 "2 runs, 0 done before, 2 to run \(2 at a time, parallel runner\)" -- \
  "$BIN" sweep "$TMP/wall.spec" --out "$TMP/p" --jobs 2 --runner parallel
[[ $(ls "$TMP/p/runs") == $(ls "$TMP/s/runs") ]] || fail "parallel: other run folders than local"
for id in $(ls "$TMP/s/runs"); do
  python3 "$SRC/scripts/same-plan.py" "$TMP/s/runs/$id/plan.json" "$TMP/p/runs/$id/plan.json" \
    >/dev/null || fail "run $id: parallel and local plans differ"
  jq -e '.plan_exit == 0 and .verify_exit == 0 and .concurrent_runs == 2' \
    "$TMP/p/runs/$id/run.json" >/dev/null || fail "parallel run.json: $(cat "$TMP/p/runs/$id/run.json")"
done
[[ $(wc -l <"$TMP/p/parallel/joblog") -eq 3 ]] || fail "joblog: $(cat "$TMP/p/parallel/joblog")"
rm "$TMP/p/runs/$first/run.json"
expect_exit 0 "2 runs, 1 done before, 1 to run" -- \
  "$BIN" sweep "$TMP/wall.spec" --out "$TMP/p" --runner parallel
[[ $(wc -l <"$TMP/p/parallel/joblog") -eq 2 ]] || fail "resumed joblog: $(cat "$TMP/p/parallel/joblog")"
expect_exit 2 "only for --runner slurm" -- "$BIN" sweep "$TMP/wall.spec" --out "$TMP/p" --no-submit

# A design file named relative to the sweep's working directory: each run plans it from there,
# wherever its runner starts it (here GNU parallel, started from another folder).
mkdir -p "$TMP/rel"
"$BIN" generate wall --param bricks=2 --param courses=1 --out "$TMP/rel/wall.json" >/dev/null
printf 'design wall.json\nseed: 1\n' >"$TMP/rel/file.spec"
bin=$(realpath "$BIN")
(cd "$TMP/rel" && "$bin" sweep file.spec --out ../f --runner parallel >/dev/null) ||
  fail "a sweep of a design file by a relative path"
jq -e '.plan_exit == 0 and .verify_exit == 0' "$TMP"/f/runs/*/run.json >/dev/null ||
  fail "relative design file: $(cat "$TMP"/f/runs/*/plan.log)"

# Slurm, not submitted: one array task per unfinished run, --jobs at a time, a log per task.
printf 'generate wall bricks=2 courses=1\nseed: 1 2 3 4\n' >"$TMP/four.spec"
cp -r "$TMP/s" "$TMP/q"
expect_exit 0 "wrote .*/slurm/sweep.sbatch \(2 tasks, 3 at a time\)" -- \
  "$BIN" sweep "$TMP/four.spec" --out "$TMP/q" --runner slurm --jobs 3 --no-submit \
  --sbatch-args="--partition=short --time=01:00:00"
script=$TMP/q/slurm/sweep.sbatch
grep -qx '#SBATCH --array=0-1%3' "$script" || fail "array: $(cat "$script")"
grep -qxF "#SBATCH --output=$TMP/q/slurm/logs/%A_%a.out" "$script" || fail "logs: $(cat "$script")"
grep -qx '#SBATCH --partition=short' "$script" && grep -qx '#SBATCH --time=01:00:00' "$script" ||
  fail "--sbatch-args: $(cat "$script")"
[[ -d $TMP/q/slurm/logs ]] || fail "no slurm/logs folder"
tasks=$(sed -n 's/^mapfile -t ids <.\(.*\).$/\1/p' "$script")
[[ $(wc -l <"$tasks") -eq 2 ]] || fail "task list $tasks: $(cat "$tasks")"
while read -r id; do
  [[ -f $TMP/q/runs/$id/args.json && ! -f $TMP/q/runs/$id/run.json ]] ||
    fail "task $id is not an unfinished run"
done <"$tasks"
bash -n "$script" || fail "the script is not bash"
expect_exit 2 "--sbatch-args: partition=short: expected sbatch options as --name=value" -- \
  "$BIN" sweep "$TMP/four.spec" --out "$TMP/q" --runner slurm --no-submit --sbatch-args=partition=short

# sbatch's refusal (here: a Slurm configuration without a cluster) and a missing GNU parallel are
# one-line errors.
: >"$TMP/empty.conf"
expect_exit 2 "sweep.sbatch: sbatch refused it \(exit 1\): sbatch: fatal: Unable to process" -- \
  env SLURM_CONF="$TMP/empty.conf" "$BIN" sweep "$TMP/four.spec" --out "$TMP/q" --runner slurm
expect_exit 2 "^error: parallel: cannot start it: No such file or directory \(not installed\?" -- \
  env PATH=/nonexistent "$(realpath "$BIN")" sweep "$TMP/four.spec" --out "$TMP/q" --runner parallel

# Status of the partly done sweep: 2 done, 2 pending; a started run (this shell's process) is
# running, one whose process is gone pending again, a run.json with a failed verify is failed.
expect_exit 0 "4 runs: 2 done, 0 running, 0 failed, 2 pending" -- "$BIN" sweep status "$TMP/q"
read -r run_a run_b < <(tr '\n' ' ' <"$tasks")
printf '{"format": "baustelle-sweep-started", "version": 1, "machine": "%s", "pid": %d}\n' \
  "$(hostname)" $$ >"$TMP/q/runs/$run_a/started"
sleep 0 &
gone=$!
wait $gone
printf '{"format": "baustelle-sweep-started", "version": 1, "machine": "%s", "pid": %d}\n' \
  "$(hostname)" $gone >"$TMP/q/runs/$run_b/started"
jq '.verify_exit = 1' "$TMP/q/runs/$first/run.json" >"$TMP/run.json" && mv "$TMP/run.json" "$TMP/q/runs/$first/run.json"
expect_exit 0 "4 runs: 1 done, 1 running, 1 failed, 1 pending" -- "$BIN" sweep status "$TMP/q"
status=$("$BIN" sweep status "$TMP/q")
grep -q "^$run_a  running  generate wall bricks=2 courses=1: on $(hostname)$" <<<"$status" &&
  grep -q "^$run_b  pending  .*: interrupted" <<<"$status" &&
  grep -q "^$first  failed   .*verify exit 1" <<<"$status" || fail "status: $status"
"$BIN" sweep status "$TMP/q" --json >"$TMP/status.json"
jq -e --arg a "$run_a" '.format == "baustelle-sweep-status" and .version == 1 and .total == 4 and
       .counts == {"done": 1, "running": 1, "failed": 1, "pending": 1} and
       (.runs[] | select(.id == $a) | .state) == "running"' "$TMP/status.json" >/dev/null ||
  fail "status --json: $(cat "$TMP/status.json")"
expect_exit 2 "not a sweep" -- "$BIN" sweep status "$TMP"

expect_exit 0 "" -- "$BIN" sweep collect "$TMP/s" --csv "$TMP/t.csv" --json "$TMP/t.json"
grep -q "<svg" "$TMP/s/table1.svg" && grep -q "neighbors" "$TMP/s/table1.svg" ||
  fail "no Table I figure with the paper's rows in $TMP/s/table1.svg"
expect_exit 0 "" -- "$BIN" sweep collect "$TMP/s" --figure "$TMP/fig.svg" --csv "$TMP/t2.csv"
grep -q "<svg" "$TMP/fig.svg" || fail "--figure: no $TMP/fig.svg"
[[ $(wc -l <"$TMP/t.csv") -eq 3 ]] || fail "expected a header and 2 rows: $(cat "$TMP/t.csv")"
head -1 "$TMP/t.csv" | grep -q "^id,design,seed,plan_exit,complete,verified" ||
  fail "CSV header: $(head -1 "$TMP/t.csv")"
jq -e '.format == "baustelle-sweep-table" and (.runs | length) == 2 and
       all(.runs[]; .complete and .verified and .parts_placed == .parts_total)' "$TMP/t.json" \
  >/dev/null || fail "table: $(cat "$TMP/t.json")"
expect_exit 2 "not a sweep" -- "$BIN" sweep collect "$TMP"
finish
