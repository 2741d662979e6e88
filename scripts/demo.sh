#!/usr/bin/env bash
# The main job on the built-in default design (see README).
set -euo pipefail
bin=$1
out=$2
mkdir -p "$out"
"$bin" generate buga --seed 1 --out "$out/buga.json"
"$bin" picture "$out/buga.json" --out "$out/buga.svg"
echo "demo: wrote $out/buga.json and $out/buga.svg"
