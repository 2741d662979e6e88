#!/usr/bin/env bash
# `baustelle plan --threads N` gives the plan of one thread (docs/cli.md, "Threads"): the files
# are identical apart from their wall-clock measurements. The 30-cell shell has subgoals whose
# P_full fails (P_RRT, run beside it with 2 threads, is taken) and one whose first candidate
# fails (3 threads evaluate the second beside it); the wall is also certified (--stability
# certify: candidates are evaluated ahead only when they need no certification of their own).
source "$(dirname "$0")/common.bash"

# The plan without its wall-clock measurements (docs/plan-format.md: every one is a "seconds").
strip() { jq -S 'del(.. | .seconds?)' "$1"; }

# same NAME ARGS...: plans with --threads 1, 2 and 3 and compares each with the first.
same() {
  local name=$1
  shift
  for n in 1 2 3; do
    "$BIN" -q plan "$@" --threads "$n" --out "$TMP/$name.$n.json" --no-progress ||
      fail "$name: --threads $n exited $?"
  done
  for n in 2 3; do
    cmp -s <(strip "$TMP/$name.1.json") <(strip "$TMP/$name.$n.json") ||
      fail "$name: --threads $n gave another plan than --threads 1"
  done
}

wall=(--generate wall --param bricks=3 --param courses=3)
same wall "${wall[@]}" --seed 3
same wall-certify "${wall[@]}" --seed 3 --stability certify
same shell --generate buga --param cells=30

# The shell's run went through both kinds of speculation (else the test proves less).
jq -e '[.subgoals[] | select(.bound_used == "rrt")] | length > 0' "$TMP/shell.1.json" \
  >/dev/null || fail "no subgoal of the shell fell back to P_RRT"
jq -e '[.subgoals[] | select(.candidates.evaluated > 1)] | length > 0' "$TMP/shell.1.json" \
  >/dev/null || fail "no subgoal of the shell evaluated a second candidate"

# The thread count is not recorded, so a run resumed with another one continues the same plan.
jq -e '.options | has("threads") | not' "$TMP/wall.1.json" >/dev/null ||
  fail "the plan records --threads"

expect_exit 2 "--threads: .*between 1 and 256" -- "$BIN" plan "${wall[@]}" --threads 0 \
  --out "$TMP/bad.json"

finish
