#!/usr/bin/env bash
# `baustelle stability`: a free-standing arch stands (0), without its keystone it falls (1) and
# names the parts that fall, bad ids and options are bad input (2).
source "$(dirname "$0")/common.bash"

"$BIN" generate arch --param voussoirs=15 --param pier_height=0 --out "$TMP/arch.json" >/dev/null ||
  fail "generate arch"
expect_exit 0 "stands" -- "$BIN" stability "$TMP/arch.json"
all_but_keystone=$(printf 'P%03d,' 0 1 2 3 4 5 6 8 9 10 11 12 13 14)
expect_exit 1 "does NOT stand" -- "$BIN" stability "$TMP/arch.json" --placed "$all_but_keystone"
expect_exit 1 '"all_stand": false' -- "$BIN" stability "$TMP/arch.json" --placed "$all_but_keystone" --json
# Every prefix of a bottom-up order: the half arches fall until the keystone closes the arch.
printf '["P000", "P014", "P001", "P013", "P002", "P012", "P003", "P011", "P004", "P010", "P005", "P009", "P006", "P008", "P007"]' > "$TMP/order.json"
expect_exit 1 '"first_failure": [0-9]+' -- "$BIN" stability "$TMP/arch.json" --order "$TMP/order.json" --json
expect_exit 2 "no part with id" -- "$BIN" stability "$TMP/arch.json" --placed P000,NOPE
expect_exit 2 "mu" -- "$BIN" stability "$TMP/arch.json" --mu -1
expect_exit 2 "order.txt" -- "$BIN" stability "$TMP/arch.json" --order "$TMP/order.txt"
finish
