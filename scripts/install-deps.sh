#!/usr/bin/env bash
# Installs the Debian packages Baustelle needs. Idempotent: a no-op when all are present.
# Usage (as root on Debian 12): scripts/install-deps.sh
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config clang-format
  clang libclang-rt-14-dev  # make fuzz: libFuzzer and ASan for clang
  libeigen3-dev libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libfcl-dev libccd-dev libbullet-dev libqhull-dev libsuitesparse-dev
  coinor-libclp-dev coinor-libcbc-dev coinor-libipopt-dev libglpk-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev libtbb-dev
  liburdfdom-dev libtinyobjloader-dev libgtest-dev libgmock-dev libbenchmark-dev
  jq
  parallel                                  # baustelle sweep --runner parallel (docs/sweeps.md)
  slurmctld slurmd slurm-client munge       # baustelle sweep --runner slurm; make slurm-test
  pybind11-dev python3-dev python3-numpy python3-pytest  # the Python module (docs/python.md)
  chromium
)
# Node.js (with npm) builds the report viewer. The base image has nodesource's nodejs 20, which
# bundles npm; Debian's own nodejs needs its separate npm package.
if ! command -v node >/dev/null; then packages+=(nodejs npm); elif ! command -v npm >/dev/null; then packages+=(npm); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} > 0)); then
  echo "install-deps: installing ${missing[*]}"
  sudo_cmd=()
  if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# The viewer's npm packages, exactly as locked (a no-op when node_modules matches the lockfile).
viewer=$(cd "$(dirname "$0")/.." && pwd)/viewer
if [[ ! -f $viewer/node_modules/.package-lock.json || $viewer/package-lock.json -nt $viewer/node_modules/.package-lock.json ]]; then
  echo "install-deps: npm ci in viewer/"
  (cd "$viewer" && npm ci --prefer-offline --no-audit --no-fund --loglevel=error)
fi
