#!/usr/bin/env bash
# generate / inspect / picture from the command line, and bad input giving exit code 2.
source "$(dirname "$0")/common.bash"

expect_exit 0 "parts +17" -- "$BIN" generate arch --param voussoirs=15 --seed 3 --out "$TMP/arch.json"
[[ -s "$TMP/arch.json" ]] || fail "generate wrote no file"
expect_exit 0 "parts +17" -- "$BIN" inspect "$TMP/arch.json"
expect_exit 0 '"parts": 17' -- "$BIN" inspect --json "$TMP/arch.json"
expect_exit 0 "" -- "$BIN" picture "$TMP/arch.json" --out "$TMP/arch.svg"
grep -q "<svg" "$TMP/arch.svg" || fail "picture is not an SVG"

# Usage errors and bad input: exit code 2 with a one-line message naming the problem.
expect_exit 2 "unknown|generator" -- "$BIN" generate castle
expect_exit 2 "span" -- "$BIN" generate arch --param span=-4
expect_exit 2 "'abc' is not a finite number" -- "$BIN" generate arch --param span=abc
expect_exit 2 "" -- "$BIN" inspect
expect_exit 2 "missing.json" -- "$BIN" inspect "$TMP/missing.json"
head -c 300 "$TMP/arch.json" > "$TMP/truncated.json"
expect_exit 2 "truncated.json" -- "$BIN" inspect "$TMP/truncated.json"
expect_exit 0 "generate" -- "$BIN" --help
expect_exit 0 "seed" -- "$BIN" generate --help
finish
