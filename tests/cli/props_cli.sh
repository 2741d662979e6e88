#!/usr/bin/env bash
# Certified stability (issue 14) end to end: a dry voussoir arch planned with
# --stability certify stands at every step on the temporary props the plan lists, each removed
# once the keystone is in; the verifier checks that claim on its own, and rejects the plan with a
# prop removed one subgoal too early, without its props, or with a prop that does not touch its
# part. Its report shows the props and the verdicts (in the browser too).
source "$(dirname "$0")/common.bash"

# Piers as wide as the arch is thick (0.6 m) hold its thrust: the finished arch stands dry.
"$BIN" -q plan --generate arch --param thickness=0.6 --seed 1 --out "$TMP/arch.json" --no-progress \
  --stability certify >/dev/null 2>"$TMP/plan.log" || fail "plan the arch: $(tail -3 "$TMP/plan.log")"
P=$TMP/arch.json
jq -e '.complete and .options.stability == "certify" and .options.mu == 0.7 and
       (.props | length) > 0 and all(.props[]; .removed_after >= .installed_before)' "$P" \
  >/dev/null || fail "the plan's props: $(jq -c '.props' "$P" | head -c 600)"
"$BIN" verify "$P" --json "$TMP/verify.json" >"$TMP/verify.out" 2>&1 || fail "verify: $(tail -3 "$TMP/verify.out")"
grep -Eq "props: [0-9]+ installed, at most [0-9]+ at once, 0 left standing" "$TMP/verify.out" ||
  fail "verify's props line: $(cat "$TMP/verify.out")"
grep -q "stability: every placement step stands with the props then standing" "$TMP/verify.out" ||
  fail "verify's stability line: $(cat "$TMP/verify.out")"

# The crew's window (docs/plan-format.md): the robots rest at the start of every subgoal with prop
# events for events x prop_event_seconds (600 s by default), the props' times on that schedule.
python3 - "$P" <<'PY' || fail "the crew's windows in the certified arch's plan"
import json, sys
plan = json.load(open(sys.argv[1]))
d, t, props = plan["options"]["prop_event_seconds"], plan["trajectory"]["t"], plan["props"]
assert d == 600, d
windows = 0
for s in plan["subgoals"]:
    i, T = s["index"], s["t_begin"]
    out = [p for p in props if p["removed_after"] == i - 1]
    into = [p for p in props if p["installed_before"] == i]
    for j, p in enumerate(out):
        assert abs(p["t_removed"] - (T + (j + 1) * d)) < 1e-6, (i, p)
    for k, p in enumerate(into):
        assert abs(p["t_installed"] - (T + (len(out) + k) * d)) < 1e-6, (i, p)
    D = (len(out) + len(into)) * d
    if D == 0:
        continue
    windows += 1
    b = t.index(T)
    assert abs(t[b + 1] - (T + D)) < 1e-6, (i, t[b + 1], T + D)
    for robot in ("crane", "mobile"):
        assert plan["trajectory"][robot][b + 1] == plan["trajectory"][robot][b], (i, robot)
assert windows >= 2, windows
PY

# The props that come out last, one subgoal earlier: the state they leave falls.
jq '(.props | map(.removed_after) | max) as $m |
    .props |= map(if .removed_after == $m then .removed_after = $m - 1 |
                  .t_removed = .t_installed else . end)' "$P" >"$TMP/early.json"
expect_exit 1 "unstable .*come out after subgoal [0-9]+ too early" -- "$BIN" verify "$TMP/early.json"
# Without its props the arch falls while it is built.
jq 'del(.props)' "$P" >"$TMP/bare.json"
expect_exit 1 "unstable +P0[0-9]+: after placing" -- "$BIN" verify "$TMP/bare.json" --json "$TMP/bare.verify.json"
# A prop 5 cm below the part it should hold.
jq '.props[0].top[2] -= 0.05' "$P" >"$TMP/low.json"
expect_exit 1 "prop +S1, P[0-9]+: prop S1 cannot stand there: its head is [0-9.]+ mm from" -- \
  "$BIN" verify "$TMP/low.json"

# The report (docs/report.md): the props in the viewer's data, their count per subgoal in
# props.svg and the summary, the verifier's verdict per step in the part panel; each checked
# against the plan file and the verifier's JSON by tests/cli/props_report_check.py.
expect_exit 0 "index.html" -- "$BIN" report "$P" --out "$TMP/report" --stability
python3 "$SRC/tests/cli/props_report_check.py" "$P" "$TMP/report" "$TMP/verify.json" "$TMP/verify.out" ||
  fail "the report of the certified arch"
# Without its props the verdicts are the verifier's unstable steps (some parts fall).
expect_exit 0 "index.html" -- "$BIN" report "$TMP/bare.json" --out "$TMP/bare-report" --stability
python3 "$SRC/tests/cli/props_report_check.py" "$TMP/bare.json" "$TMP/bare-report" "$TMP/bare.verify.json" ||
  fail "the report of the arch without props"
# The viewer in headless Chromium: a prop drawn while it stands, not before nor after.
"$BIN" generate arch --param thickness=0.6 --seed 1 --out "$TMP/arch.design.json" >/dev/null || fail "generate"
ART=$(cd "$(dirname "$BIN")/.." && pwd)/test-artefacts/props
node "$SRC/tests/browser/report_test.mjs" "$TMP/report" "$TMP/arch.design.json" "$ART" "$P" --no-play ||
  fail "browser test of the certified arch's report (screenshots in $ART)"

# The frames export: every prop a cylinder of the plan's radius with the span it stands.
expect_exit 0 "written" -- "$BIN" export "$P" --frames "$TMP/arch.frames.json"
jq -e --slurpfile plan "$P" '
  [.shapes[] | select(.owner | startswith("prop:")) |
   {id: .name, owner, type, radius, t_installed, t_removed}] ==
  ($plan[0] as $p | $p.props | map({id, owner: ("prop:" + .id), type: "cylinder",
   radius: $p.options.prop_radius, t_installed,
   t_removed: (if .removed_after < 0 then -1 else .t_removed end)}))' "$TMP/arch.frames.json" \
  >/dev/null || fail "the frames' props: $(jq -c '[.shapes[] | select(.owner | startswith("prop:"))]' \
  "$TMP/arch.frames.json" | head -c 400)"

# Back to COMPAS (export --compas): every prop of the plan is a node attribute of its part.
expect_exit 0 "written" -- "$BIN" export "$P" --compas "$TMP/arch.compas.json"
jq -e --slurpfile plan "$P" '
  [.data.graph.data.node[] | .part as $p | .props[] | {id, part: $p, top, installed_before,
   removed_after, t_installed, t_removed}] | sort_by(.id) ==
  ($plan[0].props | map({id, part, top, installed_before, removed_after, t_installed,
   t_removed}) | sort_by(.id))' "$TMP/arch.compas.json" >/dev/null ||
  fail "the COMPAS export's props: $(jq -c '[.data.graph.data.node[].props]' "$TMP/arch.compas.json" | head -c 400)"

# Ranking only (the default): no props, and the plan claims nothing (the states are
# information).
"$BIN" -q plan --generate arch --param thickness=0.6 --seed 1 --out "$TMP/rank.json" --no-progress \
  >/dev/null 2>&1 || fail "plan (rank)"
jq -e '(has("props") | not) and .options.stability == "rank"' "$TMP/rank.json" >/dev/null ||
  fail "rank plan has props"
expect_exit 0 "plan verifies" -- "$BIN" verify "$TMP/rank.json"

expect_exit 2 "--stability: .*unknown \(use certify or rank\)" -- \
  "$BIN" plan --generate arch --out "$TMP/x.json" --stability maybe
expect_exit 2 "--prop-capacity" -- "$BIN" plan --generate arch --out "$TMP/x.json" --prop-capacity 0
finish
