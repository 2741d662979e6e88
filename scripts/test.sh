#!/usr/bin/env bash
# Every test (`make test`, and the first step of .ci/run): two builds, each test in one of them.
#   release (GCC, -O2, build/): the CLI, and its end-to-end tests tests/cli/*.sh (label e2e);
#   asan (GCC, ASan+UBSan, build-asan/): the unit tests (label unit);
#   fuzz (clang, libFuzzer, build-fuzz/): the fuzz harnesses and the six modules they read with.
# The end-to-end tests run beside the asan build (most of their time is plan_cli.sh on one core,
# which would leave the other core idle); the unit tests run after it, the fuzz build beside them,
# then each fuzz harness for FUZZ_SECONDS (default 5): the seeds and fuzz/regressions/ replayed,
# then new inputs. Each step
# prints its wall time; the e2e output is printed after the asan step. Exit 1 when any failed.
# Usage: scripts/test.sh [FUZZ_SECONDS]    (JOBS= the build and ctest parallelism)
set -uo pipefail
cd "$(dirname "$0")/.."
fuzz_seconds=${1:-5}
jobs=${JOBS:-$(nproc)}
failed=()
step() {
  local name=$1 start=$SECONDS rc=0
  shift
  echo "== $name"
  "$@" || rc=$?
  echo "== $name: $((SECONDS - start)) s$( ((rc == 0)) || echo ", FAILED (exit $rc)")"
  ((rc == 0)) || failed+=("$name")
  return $rc
}
release_build() { cmake --preset release >/dev/null && cmake --build build -j "$jobs"; }
asan_build() { cmake --preset asan >/dev/null && cmake --build build-asan -j "$jobs"; }

step "release build (the CLI)" release_build || exit 1
start=$SECONDS
mkdir -p build
ctest --preset release -j "$jobs" >build/e2e-tests.log 2>&1 &
e2e=$!
step "asan build (unit tests)" asan_build
asan_built=$?
e2e_rc=0
wait "$e2e" || e2e_rc=$?
echo "== end-to-end tests (release, beside the asan build): $((SECONDS - start)) s$( ((e2e_rc == 0)) || echo ", FAILED (exit $e2e_rc)")"
cat build/e2e-tests.log
((e2e_rc == 0)) || failed+=("end-to-end tests")
if ((asan_built == 0)); then
  # The fuzz build (clang, six modules) beside the unit tests, on both cores: the unit tests'
  # last executables (verify_test, komo_test) leave one idle.
  start=$SECONDS
  JOBS=$jobs bash scripts/fuzz.sh 0 >build/fuzz-build.log 2>&1 &
  fuzz_build=$!
  step "unit tests (asan)" ctest --preset asan -j "$jobs"
  fuzz_built=0
  wait "$fuzz_build" || fuzz_built=$?
  echo "== fuzz build (clang, beside the unit tests): $((SECONDS - start)) s$( ((fuzz_built == 0)) || echo ", FAILED (exit $fuzz_built)")"
  if ((fuzz_built == 0)); then
    step "fuzz (${fuzz_seconds} s per harness)" bash scripts/fuzz.sh "$fuzz_seconds"
  else
    cat build/fuzz-build.log
    failed+=("fuzz build")
  fi
fi
if ((${#failed[@]} > 0)); then
  echo "tests failed: $(IFS=,; echo "${failed[*]}")"
  exit 1
fi
echo "all tests passed"
