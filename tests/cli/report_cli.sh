#!/usr/bin/env bash
# `baustelle report`: a small synthetic plan (tests/browser/make_fixture.mjs) with its frames,
# two runs for the comparison; the files, the SVGs well-formed, bad input giving exit code 2, and
# the page in headless Chromium (tests/browser/report_test.mjs; screenshot and metrics in
# <build>/test-artefacts/report/).
source "$(dirname "$0")/common.bash"
ART=$(cd "$(dirname "$BIN")/.." && pwd)/test-artefacts/report

expect_exit 0 "parts +9" -- "$BIN" generate arch --param voussoirs=7 --seed 3 --out "$TMP/arch.json"
node "$SRC/tests/browser/make_fixture.mjs" "$TMP/arch.json" "$TMP" a neighbors 2 >/dev/null || fail "fixture a"
node "$SRC/tests/browser/make_fixture.mjs" "$TMP/arch.json" "$TMP" b statics 1 >/dev/null || fail "fixture b"

expect_exit 0 "index.html" -- "$BIN" report "$TMP/a.plan.json" "$TMP/b.plan.json" --frames "$TMP/a.frames.json" --out "$TMP/report"
for f in index.html data.js sequence_1.svg sequence_2.svg horizon.svg cumulative_time.svg bound_time_1.svg bound_time_2.svg shares.svg table.svg; do
  [[ -s "$TMP/report/$f" ]] || fail "report did not write $f"
done
for f in "$TMP"/report/*.svg; do
  python3 -c "import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])" "$f" 2>/dev/null || fail "$f is not well-formed XML"
done
grep -q "window.BAUSTELLE_REPORT = {" "$TMP/report/data.js" || fail "data.js does not set BAUSTELLE_REPORT"
grep -q "neighbors" "$TMP/report/index.html" || fail "index.html lacks the comparison table"
grep -q "<script src=\"data.js\">" "$TMP/report/index.html" || fail "index.html does not load data.js"
if grep -Eq "(src|href)=\"https?:" "$TMP/report/index.html"; then fail "index.html refers to the network"; fi

# A single plan: no numbered figures.
expect_exit 0 "index.html" -- "$BIN" report "$TMP/a.plan.json" --frames "$TMP/a.frames.json" --out "$TMP/single" --title "arch test"
[[ -s "$TMP/single/sequence.svg" && -s "$TMP/single/bound_time.svg" ]] || fail "single-plan figures missing"
grep -q "arch test" "$TMP/single/index.html" || fail "--title not used"

# Bad input: exit code 2 naming the problem.
expect_exit 2 "missing.plan.json" -- "$BIN" report "$TMP/missing.plan.json" --frames "$TMP/a.frames.json" --out "$TMP/x"
expect_exit 2 "format" -- "$BIN" report "$TMP/a.frames.json" --frames "$TMP/a.frames.json" --out "$TMP/x"
expect_exit 2 "baustelle-frames" -- "$BIN" report "$TMP/a.plan.json" --frames "$TMP/a.plan.json" --out "$TMP/x"
head -c 500 "$TMP/a.frames.json" >"$TMP/cut.json"
expect_exit 2 "cut.json" -- "$BIN" report "$TMP/a.plan.json" --frames "$TMP/cut.json" --out "$TMP/x"
expect_exit 2 "out" -- "$BIN" report "$TMP/a.plan.json"

# The page in a real browser.
if ! node "$SRC/tests/browser/report_test.mjs" "$TMP/report" "$TMP/arch.json" "$ART/synthetic"; then
  fail "browser test of the synthetic plan (see above; screenshot in $ART/synthetic)"
fi

# A real plan (baustelle plan, 3 bricks), replayed through the verifier's frames export (robots'
# collision shapes from the URDFs), with the equilibrium verdicts.
expect_exit 0 "complete" -- "$BIN" plan --generate wall --param bricks=3 --param courses=1 --out "$TMP/wall.plan.json" --no-progress
expect_exit 0 "" -- "$BIN" generate wall --param bricks=3 --param courses=1 --out "$TMP/wall.json"
expect_exit 0 "index.html" -- "$BIN" report "$TMP/wall.plan.json" --out "$TMP/wall" --stability --stride 2
grep -q '"owner":"crane"' "$TMP/wall/data.js" || fail "the real plan's report has no crane shapes"
grep -q '"owner":"mobile"' "$TMP/wall/data.js" || fail "the real plan's report has no mobile robot shapes"
grep -q '"stable":true' "$TMP/wall/data.js" || fail "no stability verdicts with --stability"
if ! node "$SRC/tests/browser/report_test.mjs" "$TMP/wall" "$TMP/wall.json" "$ART/wall"; then
  fail "browser test of a real plan (see above; screenshot in $ART/wall)"
fi
finish
