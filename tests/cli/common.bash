# Helpers for the CLI end-to-end tests (sourced; not a test itself).
set -uo pipefail
BIN=$1
SRC=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
failures=0

fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# expect_exit CODE PATTERN -- command...: runs the command, checks its exit code and that its
# stderr+stdout match the extended regex PATTERN.
expect_exit() {
  local code=$1 pattern=$2
  shift 3
  local output rc
  output=$("$@" 2>&1)
  rc=$?
  if [[ $rc -ne $code ]]; then
    fail "'$*' exited $rc, expected $code; output: $output"
  elif ! grep -Eq -- "$pattern" <<<"$output"; then
    fail "'$*' output does not match /$pattern/: $output"
  fi
}

finish() {
  if ((failures)); then
    echo "$failures check(s) failed"
    exit 1
  fi
  echo "all checks passed"
}
