#!/usr/bin/env bash
# The main job on the built-in default design (see README): plan the default pavilion, verify
# the plan independently, print its statistics, draw the placement order, write the report.
# Exit code: the planner's (0 every part placed, 1 some left), or the verifier's when it fails.
set -uo pipefail
bin=$1
out=$2
mkdir -p "$out"
"$bin" generate buga --seed 1 --out "$out/buga.json" || exit $?
"$bin" picture "$out/buga.json" --out "$out/buga.svg" || exit $?

"$bin" plan --design "$out/buga.json" --seed 1 --out "$out/plan.json"
plan_rc=$?
((plan_rc <= 1)) || exit "$plan_rc"
partial=()
((plan_rc == 0)) || partial=(--partial)
"$bin" verify "$out/plan.json" "${partial[@]}" --json "$out/verify.json"
verify_rc=$?
"$bin" picture "$out/buga.json" --plan "$out/plan.json" --out "$out/order.svg" || exit $?
"$bin" report "$out/plan.json" --out "$out/report" || exit $?
echo "demo: plan $out/plan.json, verification $out/verify.json, placement order $out/order.svg"
echo "demo: open $out/report/index.html in a browser"
((verify_rc == 0)) || exit "$verify_rc"
exit "$plan_rc"
