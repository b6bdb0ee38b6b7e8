#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, docs/fuzzing.md) in ./build-fuzz with clang-14 and runs each
# for SECONDS (default 30) on a copy of its seed corpus fuzz/corpus/TARGET, so that the committed
# corpus never grows. Prints one summary line per target; exits 1 if any target crashed (a
# sanitizer report included), leaked, timed out or ran out of memory: its reproducer and log are
# in the output folder.
#   CFID_FUZZ_TARGETS="scene cli"  only these targets (default: all)
#   CFID_FUZZ_OUT=DIR              logs, grown corpora and reproducers (default: build-fuzz/runs)
#   CFID_FUZZ_SKIP_BUILD=1         run the targets already built (several runs of this script at
#                                  once must not build in build-fuzz together)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
read -r -a targets <<< "${CFID_FUZZ_TARGETS:-hypotheses sensor scene mesh readings readings_stream library cli}"
# Absolute: the cli target changes into its own work folder at start-up.
out="$(realpath -m "${CFID_FUZZ_OUT:-build-fuzz/runs}")"

if [[ -z ${CFID_FUZZ_SKIP_BUILD:-} ]]; then
  scripts/install-deps.sh
  # -O1 with line tables and without -DNDEBUG: fast to build, assertions on, traces with lines.
  CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
    -DCFID_BUILD_FUZZERS=ON -DCFID_BUILD_TESTS=OFF -DCFID_BUILD_BENCH=OFF > /dev/null
  cmake --build build-fuzz -j"$(nproc)" --target "${targets[@]/%/_fuzzer}"
fi

# Leaks inside third-party libraries that cfid cannot fix (scripts/lsan.supp says which).
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
failed=0
for target in "${targets[@]}"; do
  dir="$out/$target"
  rm -rf "$dir"
  mkdir -p "$dir/corpus"
  cp fuzz/corpus/"$target"/* "$dir/corpus/"
  flags=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
         -artifact_prefix="$dir/")
  [[ -f fuzz/$target.dict ]] && flags+=(-dict="$PWD/fuzz/$target.dict")
  # The command line prints answers and one error line per refused input: noise in the log
  # (libFuzzer and the sanitizers still report on a copy of stderr).
  [[ $target == cli ]] && flags+=(-close_fd_mask=3)
  status=0
  "build-fuzz/fuzz/${target}_fuzzer" "${flags[@]}" "$dir/corpus" > "$dir/log" 2>&1 || status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: //p' "$dir/log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: //p' "$dir/log")
  last=$(grep -E '^#[0-9]+.* cov: ' "$dir/log" | tail -n 1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<< "$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<< "$last")
  findings=$(find "$dir" -maxdepth 1 -regex '.*/\(crash\|leak\|timeout\|oom\)-.*' | wc -l)
  printf '%-16s %10s execs %7s exec/s  cov %5s  ft %6s  corpus %5s  crashes %s\n' "$target" \
    "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "$(ls "$dir/corpus" | wc -l)" "$findings"
  if [[ $status -ne 0 || $findings -ne 0 ]]; then
    failed=1
    echo "$target: fuzzer exited with status $status; log: $dir/log" >&2
    grep -E 'ERROR|SUMMARY|runtime error|Test unit written|refusal message' "$dir/log" | head -n 20 >&2 || true
  fi
done
exit "$failed"
