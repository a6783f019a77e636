#!/usr/bin/env bash
# Installs what hexdual needs on Debian 12 (as root, or through sudo), then configures
# ./build and builds it: everything (the libraries, the CLI, the tests, the benchmarks and
# the Python module, build/python/hexdual*.so, for Debian's /usr/bin/python3), or only the
# targets named:  tools/setup.sh [TARGET...]   (tools/quickstart.sh: hexdual hexdual_python).
# Safe to run again.
#
# Every script configures build/ the same way (Release, HEXDUAL_WERROR=ON unless the
# environment says HEXDUAL_WERROR=OFF), so what the quick start built is reused by
# tools/test.sh, which then builds only the rest.
set -euo pipefail
cd "$(dirname "$0")/.."
pkgs=(cmake g++ make libopenmesh-dev libboost-graph-dev catch2 zlib1g-dev libbenchmark-dev
      pybind11-dev python3-dev python3-numpy libexodusii-dev
      libopenmpi-dev openmpi-bin libp4est-dev)
missing=()
for p in "${pkgs[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO=sudo
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DHEXDUAL_WERROR="${HEXDUAL_WERROR:-ON}" >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j"$(nproc)" "${targets[@]}"
