#!/usr/bin/env python3
"""Usage: scripts/same-plan.py A.json B.json. Exit 0 when the plans are the same number for number
as written (keys in file order) after removing every "seconds" key (docs/plan-format.md: the only
machine-dependent values), 1 otherwise."""
import json, sys
def load(p):
    return json.load(open(p), parse_float=lambda s: "f:" + s, parse_int=lambda s: "i:" + s,
                     object_pairs_hook=lambda kv: [(k, v) for k, v in kv if k != "seconds"])
a, b = load(sys.argv[1]), load(sys.argv[2])
print(("SAME" if a == b else "DIFF"), sys.argv[1], sys.argv[2])
sys.exit(0 if a == b else 1)
