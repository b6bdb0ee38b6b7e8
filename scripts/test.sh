#!/usr/bin/env bash
# Sets everything up from a clean clone and runs every test (GoogleTest suites through ctest).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
