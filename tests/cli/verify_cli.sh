#!/usr/bin/env bash
# `baustelle verify` and `baustelle export` on a real plan (komo-made trajectories for two
# pavilion parts, written by the verify unit tests' fixture, in tests/data/plans/): the plan
# verifies (0) as a partial plan, mutated plans fail (1) with the violation named, bad input is 2;
# the export is a valid baustelle-frames document; a two-brick wall planned by `baustelle plan`
# verifies.
source "$(dirname "$0")/common.bash"

# The verify unit tests' fixture plan, committed (the release build has no unit tests). A change
# of the pavilion generator or the robots changes the design hash it records, and verify refuses
# it: write it again with `BAUSTELLE_VERIFY_WRITE_PLAN=$PWD/tests/data/plans/pavilion-P364-P347.json
# build-asan/bin/verify_test --gtest_filter='Fixture.*'`.
cp "$SRC/tests/data/plans/pavilion-P364-P347.json" "$TMP/plan.json"
P=$TMP/plan.json

expect_exit 0 "plan verifies: 2 of 376 parts placed" -- "$BIN" verify "$P" --partial
# The fixture's first part, a leaning shell cassette on its own, does not stand dry:
# information, unless required. With the pavilion's connections (docs/design-format.md: its
# feet anchored, 50 kN) it stands; a plan from before certification claims none, so the
# verifier takes the design's.
dry=(--bolt-tension 0 --ground-bolt-tension 0)
expect_exit 0 "stability: [0-9]+ placement step\(s\) would not stand" -- "$BIN" verify "$P" --partial "${dry[@]}"
expect_exit 1 "unstable +P364" -- "$BIN" verify "$P" --partial --require-stable "${dry[@]}"
expect_exit 0 "stability: every placement step stands without temporary support" -- \
  "$BIN" verify "$P" --partial --require-stable
# Without --partial the parts left are violations.
expect_exit 1 "P000: never placed" -- "$BIN" verify "$P" --no-stability
"$BIN" verify "$P" --partial --json "$TMP/report.json" -q >/dev/null || fail "verify --json"
jq -e '.format == "baustelle-verify" and .ok == true and .parts_placed == 2 and
       .states_checked > .samples and .stability.checked == true' "$TMP/report.json" >/dev/null ||
  fail "JSON report: $(head -c 400 "$TMP/report.json")"

# Mutations: a joint over its limit, a sample out of time order, a part placed twice, a grasp
# 5 cm off at the handover, the mobile base driven through the placed P364.
jq '.trajectory.crane[100][1] = 60' "$P" >"$TMP/limit.json"
expect_exit 1 "joint_limit +crane/crane_trolley" -- "$BIN" verify "$TMP/limit.json" --partial
jq '.trajectory.t[50] = .trajectory.t[49]' "$P" >"$TMP/time.json"
expect_exit 1 "  time  " -- "$BIN" verify "$TMP/time.json" --partial
jq '.placements += [.placements[1] | .t = 1e9]' "$P" >"$TMP/twice.json"
expect_exit 1 "P347: placed 2 times" -- "$BIN" verify "$TMP/twice.json" --partial
jq '(.grasps[] | select(.part == "P364" and .robot == "mobile") | .p_HP[0]) += 0.05' "$P" \
  >"$TMP/handover.json"
expect_exit 1 "handover +P364, crane, mobile: the part's poses from the two holders off by 50" -- \
  "$BIN" verify "$TMP/handover.json" --partial
jq '.placements[0].part = "P347"' "$P" >"$TMP/support.json"
expect_exit 1 "support +P347" -- "$BIN" verify "$TMP/support.json" --partial

# Bad input.
expect_exit 2 "cannot read" -- "$BIN" verify "$TMP/missing.json"
echo '{"format": "baustelle-plan", "version": 2}' >"$TMP/v2.json"
expect_exit 2 "/version: unsupported version" -- "$BIN" verify "$TMP/v2.json"
echo '{"format": "baustelle-plan", "version": 1,' >"$TMP/broken.json"
expect_exit 2 "invalid JSON" -- "$BIN" verify "$TMP/broken.json"
jq 'del(.trajectory.t)' "$P" >"$TMP/no_t.json"
expect_exit 2 "/trajectory: missing key \"t\"" -- "$BIN" verify "$TMP/no_t.json"
"$BIN" generate wall --param bricks=2 --param courses=1 --out "$TMP/wall.json" >/dev/null ||
  fail "generate wall"
expect_exit 2 "/design/hash" -- "$BIN" verify "$P" --design "$TMP/wall.json"

# Export: compact by default (every 4th sample and the switch samples, a pose only for a shape
# that moved), the full form with --stride 1 --all-poses.
expect_exit 0 "stride 4, only moving\) written" -- "$BIN" export "$P" --frames "$TMP/compact.json"
jq -e --slurpfile plan "$P" '.format == "baustelle-frames" and .version == 1 and
       (.samples | length) < ($plan[0].trajectory.t | length) and
       (.shapes | length) > 376 and (.samples[0].poses | length) == (.shapes | length) and
       ([.samples[1].poses[] | select(. == null)] | length) > 300' \
  "$TMP/compact.json" >/dev/null || fail "compact frames document"
expect_exit 0 "stride 1, all poses\) written" -- "$BIN" export "$P" --frames "$TMP/frames.json" \
  --stride 1 --all-poses
jq -e --slurpfile plan "$P" '.format == "baustelle-frames" and .version == 1 and
       (.samples | length) == ($plan[0].trajectory.t | length) and
       (.shapes | length) > 376 and (.samples[0].poses | length) == (.shapes | length) and
       ([.samples[].poses[] | select(. == null)] | length) == 0' \
  "$TMP/frames.json" >/dev/null || fail "full frames document"
expect_exit 2 "excludes" -- "$BIN" export "$P" --frames "$TMP/x.json" --all-poses --only-moving
expect_exit 0 "written" -- "$BIN" export "$P" --frames "$TMP/small.json" --stride 10 --only-moving
jq -e '(.samples | length) < 40 and ([.samples[1].poses[] | select(. == null)] | length) > 300' \
  "$TMP/small.json" >/dev/null || fail "strided, only-moving frames"
expect_exit 2 "stride" -- "$BIN" export "$P" --frames "$TMP/x.json" --stride 0

# The planner end to end: a two-brick wall, planned and verified (the design from the file
# named in the plan, from --design, and regenerated from its origin).
"$BIN" plan --design "$TMP/wall.json" --out "$TMP/wall.plan.json" --no-progress >"$TMP/plan.log" 2>&1 ||
  fail "baustelle plan of the two-brick wall: $(tail -3 "$TMP/plan.log")"
expect_exit 0 "plan verifies: 2 of 2 parts placed \(complete\)" -- "$BIN" verify "$TMP/wall.plan.json"
# Two bricks side by side on the ground stand at every step, also when stability is required.
expect_exit 0 "every placement step stands" -- "$BIN" verify "$TMP/wall.plan.json" --require-stable
mv "$TMP/wall.json" "$TMP/wall.moved.json"
expect_exit 0 "plan verifies" -- "$BIN" verify "$TMP/wall.plan.json" --design "$TMP/wall.moved.json"
expect_exit 0 "plan verifies" -- "$BIN" verify "$TMP/wall.plan.json"  # file gone: origin
jq '.design.file = null' "$TMP/wall.plan.json" >"$TMP/wall.origin.plan.json"
expect_exit 0 "plan verifies" -- "$BIN" verify "$TMP/wall.origin.plan.json"
finish
