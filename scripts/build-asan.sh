#!/usr/bin/env bash
# The clang-14 AddressSanitizer + UndefinedBehaviorSanitizer build in ./build-asan, one compile
# of the library and the cfid binary for both of its uses: the fuzz targets (scripts/fuzz.sh) and
# the whole suite under sanitizers (scripts/sanitize.sh asan). -O1 with line tables and without
# -DNDEBUG (fast to build, assertions on, stacks with lines). Every target also carries
# libFuzzer's coverage instrumentation (-fsanitize=fuzzer-no-link, CMakeLists.txt); outside the
# fuzz targets its hooks are the sanitizer runtime's no-ops.
# Usage: scripts/build-asan.sh [TARGET...]   (default: every target)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
CC=clang-14 CXX=clang++-14 cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
  -DCFID_BUILD_FUZZERS=ON -DCFID_BUILD_TESTS=ON -DCFID_BUILD_BENCH=OFF > /dev/null
cmake --build build-asan -j"$(nproc)" ${1:+--target "$@"}
