#!/usr/bin/env bash
# Runs every Google Benchmark binary and writes its JSON next to a console summary.
set -euo pipefail
bindir=$1
out=$2
mkdir -p "$out"
shopt -s nullglob
for b in "$bindir"/*_bench; do
  name=$(basename "$b")
  echo "== $name"
  "$b" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
       --benchmark_out="$out/$name.json" --benchmark_out_format=json
done
