#!/usr/bin/env bash
# Builds the libFuzzer harnesses (the fuzz preset: clang, -fsanitize=fuzzer,address) and runs
# each for SECONDS (default 60) on its corpus: the seeds of fuzz/seeds.txt, fuzz/corpus/NAME/,
# fuzz/regressions/NAME/, and what earlier runs found (build-fuzz/corpus/NAME/, kept between runs).
# A crash, an ASan report, a leak, an uncaught exception (the CLI's "internal error") or a hang
# (an input taking more than 10 s) stops that harness; its input is in build-fuzz/artifacts/NAME/
# and the script exits 1 at the end. Put such an input into fuzz/regressions/NAME/ with its fix.
# Prints one line per harness: executions per second and the coverage reached.
# Harnesses run FUZZ_JOBS at a time (default: the cores). SECONDS 0 only builds them.
# Usage: scripts/fuzz.sh [SECONDS [NAME...]]    (make fuzz FUZZ_SECONDS=...)
set -uo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
names=("$@")
if ((${#names[@]} == 0)); then names=(design_json obj compas urdf pddl plan); fi

cmake --preset fuzz >/dev/null || exit 2
targets=()
for n in "${names[@]}"; do targets+=("fuzz_$n"); done
cmake --build build-fuzz -j "${JOBS:-$(nproc)}" --target "${targets[@]}" >/dev/null || exit 2
((seconds > 0)) || exit 0  # 0: only build them

# One harness; its summary line goes to build-fuzz/NAME.summary.
run_one() {
  local n=$1 corpus=build-fuzz/corpus/$1 seeds=build-fuzz/seeds/$1 artifacts=build-fuzz/artifacts/$1
  rm -rf "$seeds"
  mkdir -p "$corpus" "$seeds" "$artifacts"
  while read -r harness path; do
    [[ $harness == "$n" ]] && cp "$path" "$seeds/"
  done < <(grep -v '^#' fuzz/seeds.txt)
  for dir in fuzz/corpus/$n fuzz/regressions/$n; do
    [[ -d $dir ]] && cp "$dir"/* "$seeds/" 2>/dev/null
  done
  log=build-fuzz/$n.log
  # -max_len: every seed but the 68 kB plan is below 8 kB (fuzz/corpus/plan has a 4 kB plan);
  # larger inputs only slow the search. -timeout: a hang is a bug too.
  dict=()
  [[ -f fuzz/dict/$n.dict ]] && dict=(-dict="fuzz/dict/$n.dict")
  build-fuzz/bin/fuzz_"$n" "$corpus" "$seeds" "${dict[@]}" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1 -artifact_prefix="$artifacts/" \
    >"$log" 2>&1
  rc=$?
  execs=$(grep -aoE 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -aoE '[0-9]+$')
  speed=$(grep -aoE 'stat::average_exec_per_sec: *[0-9]+' "$log" | grep -aoE '[0-9]+$')
  cov=$(grep -aoE '(#[0-9]+).*cov: [0-9]+ ft: [0-9]+' "$log" | tail -1 | grep -aoE 'cov: [0-9]+ ft: [0-9]+')
  corpus_size=$(find "$corpus" -type f | wc -l)
  if ((rc != 0)); then
    echo "fuzz $n: FAILED (exit $rc) after ${execs:-?} runs; input in $artifacts/, log $log:"
    grep -aE "ERROR|SUMMARY|terminate|what\(\)|Test unit written" "$log" | head -5 | sed 's/^/  /'
    return 1
  else
    echo "fuzz $n: ${seconds} s, ${execs:-?} runs, ${speed:-?} exec/s, ${cov:-cov ?}, corpus $corpus_size"
  fi
}

# FUZZ_JOBS harnesses at a time (default: the cores), their summaries printed in order.
parallel=${FUZZ_JOBS:-${JOBS:-$(nproc)}}
pids=()
for n in "${names[@]}"; do
  while (($(jobs -rp | wc -l) >= parallel)); do wait -n; done
  run_one "$n" >"build-fuzz/$n.summary" 2>&1 &
  pids+=($!)
done
failed=0
for i in "${!names[@]}"; do
  wait "${pids[$i]}" || failed=1
  cat "build-fuzz/${names[$i]}.summary"
done
exit $failed
