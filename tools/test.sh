#!/usr/bin/env bash
# Sets up, builds with warnings as errors, and runs every test: the Catch2 suites
# (Release), the same suites under AddressSanitizer + UndefinedBehaviorSanitizer, and a
# consumer project built against the installed package. First it checks that no tracked
# file refers to files outside the repository. CI runs exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/check_standalone.sh
HEXDUAL_WERROR=ON tools/setup.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"

echo "== sanitizers (ASan + UBSan)"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DHEXDUAL_WERROR=ON -DHEXDUAL_SANITIZE=ON -DHEXDUAL_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j"$(nproc)"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir build-asan --output-on-failure -j"$(nproc)"

echo "== installed package: find_package(hexdual) from another project"
rm -rf build-install build-consumer
cmake --install build --prefix "$PWD/build-install" >/dev/null
cmake -S tests/consumer -B build-consumer -DCMAKE_PREFIX_PATH="$PWD/build-install" >/dev/null
cmake --build build-consumer -j"$(nproc)" >/dev/null
build-consumer/consumer
