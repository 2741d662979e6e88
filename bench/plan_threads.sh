#!/usr/bin/env bash
# `baustelle plan --threads N` against one thread (docs/cli.md, "Threads"): the same design planned
# RUNS times with each thread count, interleaved; GNU time's wall and CPU seconds of each run,
# the median wall time per count and its ratio to one thread, and scripts/same-plan.py on every
# plan against the first one-thread plan (the plans must be the same).
# Usage: bench/plan_threads.sh [BUILD_DIR] [RUNS] [THREADS...]   (default build, 1, 1 2)
# The design: BENCH_DESIGN (default "--generate buga --param cells=100").
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
runs=${2:-1}
shift $(($# >= 2 ? 2 : $#))
counts=("$@")
((${#counts[@]})) || counts=(1 2)
read -r -a design <<<"${BENCH_DESIGN:---generate buga --param cells=100}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for i in $(seq "$runs"); do
  for n in "${counts[@]}"; do
    # (exit 1, parts left, is still a plan to time and compare; GNU time then says so first)
    /usr/bin/time -o "$tmp/gnu.$n.$i" -f "%e %U %S" "$build/bin/baustelle" -q plan "${design[@]}" \
      --threads "$n" --out "$tmp/plan.$n.$i.json" --no-progress 2>/dev/null || true
    tail -n 1 "$tmp/gnu.$n.$i" >"$tmp/time.$n.$i"
    read -r wall user sys <"$tmp/time.$n.$i"
    echo "threads $n run $i: $wall s wall, $user+$sys s cpu"
    python3 "$root/scripts/same-plan.py" "$tmp/plan.${counts[0]}.1.json" "$tmp/plan.$n.$i.json" \
      >/dev/null || echo "threads $n run $i: NOT the plan of threads ${counts[0]}"
  done
done
median() { sort -g | awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }
base=$(for i in $(seq "$runs"); do cut -d' ' -f1 "$tmp/time.${counts[0]}.$i"; done | median)
for n in "${counts[@]}"; do
  m=$(for i in $(seq "$runs"); do cut -d' ' -f1 "$tmp/time.$n.$i"; done | median)
  echo "threads $n: median $m s wall, $(awk -v b="$base" -v m="$m" 'BEGIN { printf "%.2f", b / m }')x threads ${counts[0]}"
done
