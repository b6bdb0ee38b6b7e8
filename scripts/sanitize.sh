#!/usr/bin/env bash
# The test suite under sanitizers (docs/testing.md): the whole ctest suite in the clang
# AddressSanitizer + UndefinedBehaviorSanitizer build that the fuzz targets share
# (scripts/build-asan.sh, build-asan), and the concurrency tests (threads sharing one Identifier
# or compiling one library) built with ThreadSanitizer in build-tsan. Every target is
# instrumented, the cfid binary the command-line tests start included, and every report is
# fatal: the process exits nonzero with the report on its stderr, which fails the test (the
# command-line tests demand exit status 0 or 2 and a clean stderr of the cfid they run).
# -O1 with line tables (clang-14 for ASan, GCC 12 for TSan). Usage: scripts/sanitize.sh [asan]
# [tsan] (default both).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
root=$PWD
jobs=$(nproc)
steps=("$@")
[ ${#steps[@]} -gt 0 ] || steps=(asan tsan)

# Sanitizers slow the suite down several times (docs/results.md, "Sanitizers").
timeout=1800
common="halt_on_error=1:print_summary=1"
for step in "${steps[@]}"; do
  case $step in
    asan)
      scripts/build-asan.sh
      asan="$common:check_initialization_order=1:strict_init_order=1"
      export UBSAN_OPTIONS="$common:print_stacktrace=1"
      export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
      ASAN_OPTIONS="$asan:detect_leaks=1" \
        ctest --test-dir build-asan --output-on-failure --timeout "$timeout" -j"$jobs" -E '^MpiCliTest\.'
      # The MPI tests run under ASan + UBSan without LeakSanitizer: OpenMPI 4.1 leaks in its own
      # MPI_Init, in its event thread, and in plugins it unloads at MPI_Finalize, whose frames
      # then cannot even be named for a suppression (docs/testing.md). cfid's code on that path
      # other than app/mpi_compile.cpp is leak-checked by the tests above.
      ASAN_OPTIONS="$asan:detect_leaks=0" \
        ctest --test-dir build-asan --output-on-failure --timeout "$timeout" -j"$jobs" -R '^MpiCliTest\.'
      ;;
    tsan)
      # The concurrency tests only: threads identifying and tracking over one Identifier, each
      # with its own Workspace (and Tracker), and the parallel compile, whose parent thread
      # reads the workers' results while it reports progress. The rest of the suite is serial
      # (ASan above runs it all), and under TSan's slowdown would take far longer than CI has.
      # GCC's: clang links its ThreadSanitizer runtime statically, with its own operator new,
      # which the allocation-counting tests (tests/support/count_allocations.hpp) replace too.
      cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
        -DCFID_SANITIZE=thread -DCFID_BUILD_BENCH=OFF > /dev/null
      cmake --build build-tsan -j"$jobs" --target identify_test tracker_test library_test
      TSAN_OPTIONS="$common:second_deadlock_stack=1" \
        ctest --test-dir build-tsan --output-on-failure --timeout "$timeout" -j"$jobs" \
          -R '^(BothMethods/IdentifyThreadsTest\.|TrackerTest\.Threads|LibraryTest\.(.*Job|Parallel))'
      ;;
    *)
      echo "scripts/sanitize.sh: unknown step '$step' (asan or tsan)" >&2
      exit 2
      ;;
  esac
done
