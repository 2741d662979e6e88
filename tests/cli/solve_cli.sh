#!/usr/bin/env bash
# `baustelle solve`: one bound for one pavilion foot part (also P_RRT), its JSON output, and bad
# input.
source "$(dirname "$0")/common.bash"

"$BIN" generate buga --seed 1 --out "$TMP/buga.json" >/dev/null || fail "generate buga"
ground=$(grep -o '"id": "P[0-9]*", "mass": [0-9.e+-]*, "ground": true' "$TMP/buga.json" | head -1 |
         grep -o 'P[0-9]*')
[[ -n "$ground" ]] || fail "no ground part found in the pavilion"
expect_exit 0 "pose: feasible" -- "$BIN" solve --design "$TMP/buga.json" --part "$ground" --bound pose
expect_exit 0 "seq: feasible" -- "$BIN" solve --design "$TMP/buga.json" --part "$ground" --bound seq \
  --seed 5 --out "$TMP/solve.json"
grep -q '"format": "baustelle-solve"' "$TMP/solve.json" || fail "solve wrote no baustelle-solve JSON"
grep -q '"seed": 5' "$TMP/solve.json" || fail "the seed is not in the output"
expect_exit 0 "rrt: 4 phases" -- "$BIN" solve --design "$TMP/buga.json" --part "$ground" --bound rrt \
  --seed 2 --rrt-iterations 300 --out "$TMP/rrt.json"
grep -q '"bound": "rrt"' "$TMP/rrt.json" || fail "solve --bound rrt wrote no rrt report"
grep -q '"tree_sizes"' "$TMP/rrt.json" || fail "solve --bound rrt wrote no RRT statistics"
expect_exit 2 "rrt-resolution" -- "$BIN" solve --design "$TMP/buga.json" --part "$ground" \
  --bound rrt --rrt-resolution -1
expect_exit 2 "NOPE" -- "$BIN" solve --design "$TMP/buga.json" --part NOPE
expect_exit 2 "bound" -- "$BIN" solve --design "$TMP/buga.json" --part "$ground" --bound sideways
expect_exit 2 "part-scale" -- "$BIN" solve --design "$TMP/buga.json" --part "$ground" --part-scale 7
finish
