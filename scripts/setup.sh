#!/usr/bin/env bash
# Installs every dependency from Debian's archive, configures and builds salsa
# (Release: -O3, AVX2 + FMA: docs/CONVENTIONS.md) into build/. Idempotent: a second run installs
# nothing new and rebuilds only what changed.
#   usage: bash scripts/setup.sh            (as root, or with sudo available)
#   env:   SALSA_BUILD_DIR (default build), SALSA_JOBS (default 2)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake git libeigen3-dev libnlopt-cxx-dev libnlopt-dev libcxxopts-dev
          doctest-dev nlohmann-json3-dev libboost-dev python3 python3-matplotlib python3-numpy
          pkg-config coinor-libipopt-dev clang-format chromium zlib1g-dev libopenmpi-dev openmpi-bin)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  echo "setup: installing ${missing[*]}" >&2
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build_dir="${SALSA_BUILD_DIR:-build}"
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j"${SALSA_JOBS:-2}"
