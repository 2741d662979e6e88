#!/usr/bin/env bash
# Real design data end to end (issue 15): for each COMPAS sample (tests/data/compas, compas_cra's
# samples) `inspect` (load time, parts, convex pieces a part, interfaces, supports), `stability`
# of the whole assembly (the defaults: mu 0.5, dry), `plan --design` with the given stability
# mode and `verify`; one Markdown row a sample. The plans stay in OUT.
# Usage: bench/compas_samples.sh [BUILD_DIR] [OUT] [STABILITY]   (default build, out/compas, rank)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
out=${2:-$root/out/compas}
mode=${3:-rank}
bin=$build/bin/baustelle
mkdir -p "$out"
since() { awk -v a="$1" -v b="$EPOCHREALTIME" 'BEGIN { print b - a }'; }  # seconds, as a number
echo "| sample | load s | parts | pieces a part (min/median/max) | interfaces (ground) | supports | stands (mu 0.5, dry) | placed | plan s | verified |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for file in "$root"/tests/data/compas/*.json; do
  name=$(basename "$file" .json)
  start=$EPOCHREALTIME
  "$bin" inspect --json "$file" >"$out/$name.inspect.json"
  load=$(since "$start")
  stands=$("$bin" stability --json "$file" | jq -r 'if .all_stand then "yes" else "no" end' || true)
  start=$EPOCHREALTIME
  plan_rc=0
  "$bin" -q plan --design "$file" --stability "$mode" --out "$out/$name.plan.json" --no-progress \
    2>"$out/$name.plan.log" || plan_rc=$?
  plan_s=$(since "$start")
  verified=no
  if [ -f "$out/$name.plan.json" ] &&
    "$bin" verify "$out/$name.plan.json" >"$out/$name.verify.txt" 2>&1; then verified=yes; fi
  placed=$(jq -r '"\(.statistics.parts_placed // 0) of \(.statistics.parts_total // "?")"' \
    "$out/$name.plan.json" 2>/dev/null || echo "none (exit $plan_rc)")
  jq -r --arg name "$name" --arg load "$(printf %.2f "$load")" --arg stands "$stands" \
    --arg placed "$placed" --arg plan_s "$(printf %.1f "$plan_s")" --arg verified "$verified" \
    '"| \($name) | \($load) | \(.parts) | \(.pieces_per_part.min)/\(.pieces_per_part.median)/\(.pieces_per_part.max) | \(.interfaces) (\(.ground_interfaces)) | \(.ground_parts) | \($stands) | \($placed) | \($plan_s) | \($verified) |"' \
    "$out/$name.inspect.json"
done
