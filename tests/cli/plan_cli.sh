#!/usr/bin/env bash
# `baustelle plan` end to end on small designs: a complete plan, the same seed gives the same
# plan, a run killed mid-way and resumed gives the same plan, an unbuildable part is reported
# with the plan of the rest kept, and bad input.
source "$(dirname "$0")/common.bash"

# The plan without its wall-clock measurements (docs/plan-format.md: every one is a "seconds").
strip() { jq -S 'del(.. | .seconds?)' "$1"; }
wall=(--generate wall --param bricks=3 --param courses=3)

expect_exit 0 "complete, 10/10 parts" -- "$BIN" plan "${wall[@]}" --seed 3 --out "$TMP/a.json"
jq -e '.format == "baustelle-plan" and .version == 1 and .complete and .seed == 3' "$TMP/a.json" \
  >/dev/null || fail "plan header"
jq -e '(.placements | length) == 10 and (.subgoals | length) >= 1 and (.unplaced | length) == 0' \
  "$TMP/a.json" >/dev/null || fail "plan placements"
jq -e '(.trajectory.t | length) == (.trajectory.crane | length) and
       (.trajectory.t | length) == (.trajectory.mobile | length)' "$TMP/a.json" >/dev/null ||
  fail "trajectory arrays of unequal length"
# Strictly increasing times, grasps inside the trajectory.
jq -e '[.trajectory.t as $t | range(1; $t | length) | $t[.] > $t[. - 1]] | all' "$TMP/a.json" \
  >/dev/null || fail "trajectory times not increasing"

expect_exit 0 "plan verifies" -- "$BIN" verify "$TMP/a.json"

# A voussoir arch springing from the ground: plan, verify.
expect_exit 0 "complete" -- "$BIN" plan --generate arch --param pier_height=0 --out "$TMP/arch.json"
expect_exit 0 "plan verifies" -- "$BIN" verify "$TMP/arch.json"

# A 40-cell BUGA-like shell (the pavilion's generator at 40 cells): plan, verify.
expect_exit 0 "complete, 40/40 parts" -- "$BIN" plan --generate buga --param cells=40 \
  --out "$TMP/shell.json"
expect_exit 0 "plan verifies" -- "$BIN" verify "$TMP/shell.json"

# Same seed, same plan.
"$BIN" -q plan "${wall[@]}" --seed 3 --out "$TMP/b.json" || fail "second run"
cmp -s <(strip "$TMP/a.json") <(strip "$TMP/b.json") || fail "the same seed gave a different plan"

# A finished run leaves its plan file alone: the journal it kept while running is gone.
[[ ! -e "$TMP/a.json.journal" ]] || fail "a finished run left its journal"

# Kill a run once its journal holds a subgoal after the snapshot (docs/plan-format.md, "The
# journal"), cut its last record short as a kill while writing it would, resume: the same plan.
"$BIN" -q plan "${wall[@]}" --seed 3 --out "$TMP/c.json" &
pid=$!
for _ in $(seq 1 600); do
  n=$(wc -l <"$TMP/c.json.journal" 2>/dev/null || echo 0)
  ((n >= 2)) && break
  sleep 0.1
done
kill -9 "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
jq -e '.format == "baustelle-plan"' "$TMP/c.json" >/dev/null || fail "killed run left no valid plan"
[[ -e "$TMP/c.json.journal" ]] || fail "killed run left no journal"
killed_at=$(($(jq '.subgoals | length' "$TMP/c.json") + $(wc -l <"$TMP/c.json.journal") - 1))
printf 'fnv1a64:0123456789abcdef {"complete":false,"subgoals":[{"index":' >>"$TMP/c.json.journal"
# verify (as every command) reads the snapshot and its journal through the one plan reader.
expect_exit 0 "record .* is incomplete.*dropped" -- "$BIN" verify --partial --no-stability \
  "$TMP/c.json"
expect_exit 0 "last record .* is incomplete.*dropped" -- "$BIN" plan --resume "$TMP/c.json"
[[ ! -e "$TMP/c.json.journal" ]] || fail "the resumed run left its journal"
cmp -s <(strip "$TMP/a.json") <(strip "$TMP/c.json") ||
  fail "resumed after $killed_at subgoals, the plan differs from the uninterrupted run"

# A 14 m tower, taller than the robots reach (about 9 m): the top blocks cannot be placed.
expect_exit 1 "could not be placed" -- "$BIN" plan --generate tower --param levels=14 \
  --param blocks_per_level=1 --param block_height=1.0 --out "$TMP/tower.json"
jq -e '(.complete | not) and (.unplaced | length) > 0 and (.placements | length) > 0 and
       (.unplaced[0].reason | test("P_pose|P_seq|P_full|reach"))' "$TMP/tower.json" >/dev/null ||
  fail "tower: no report of the unplaced parts, or nothing kept"

# Bad input: one line naming the problem, exit 2.
expect_exit 2 "n-max" -- "$BIN" plan "${wall[@]}" --n-max 0 --out "$TMP/x.json"
expect_exit 2 "psi" -- "$BIN" plan "${wall[@]}" --psi sideways --out "$TMP/x.json"
expect_exit 2 "--out" -- "$BIN" plan "${wall[@]}"
echo '{"format": "something"}' >"$TMP/bad.json"
expect_exit 2 "bad.json.*not a baustelle plan" -- "$BIN" plan --resume "$TMP/bad.json" \
  "${wall[@]}"
[[ ! -e "$TMP/x.json" ]] || fail "bad input left an output file"
finish
