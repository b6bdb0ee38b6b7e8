#!/usr/bin/env bash
# Runs each libFuzzer target (fuzz/, docs/fuzzing.md) for SECONDS (default 30) on a copy of its
# seed corpus fuzz/corpus/TARGET, so that the committed corpus never grows, after building the
# targets in ./build-asan (scripts/build-asan.sh). Targets run side by side, one per core.
# Prints one summary line per target; exits 1 if any target crashed (a sanitizer report
# included), leaked, timed out or ran out of memory: its reproducer and log are in the output
# folder.
#   CFID_FUZZ_TARGETS="scene cli"  only these targets (default: all)
#   CFID_FUZZ_OUT=DIR              logs, grown corpora and reproducers (default: build-asan/runs)
#   CFID_FUZZ_JOBS=N               targets at a time (default: the number of cores)
#   CFID_FUZZ_SKIP_BUILD=1         run the targets already built (several runs of this script at
#                                  once must not build in build-asan together)
#   CFID_FUZZ_FLAGS="..."          more libFuzzer flags for every target (a campaign's, such as
#                                  -entropic_scale_per_exec_time=1)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-30}"
read -r -a targets <<< "${CFID_FUZZ_TARGETS:-hypotheses sensor scene mesh readings readings_stream library cli}"
# Absolute: the cli target changes into its own work folder at start-up.
out="$(realpath -m "${CFID_FUZZ_OUT:-build-asan/runs}")"
jobs="${CFID_FUZZ_JOBS:-$(nproc)}"

[[ -n ${CFID_FUZZ_SKIP_BUILD:-} ]] || scripts/build-asan.sh "${targets[@]/%/_fuzzer}"

# Leaks inside third-party libraries that cfid cannot fix (scripts/lsan.supp says which).
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"

# Runs one target; writes its summary line to $out/TARGET/summary, returns nonzero on a finding.
run_target() {
  local target=$1 dir="$out/$1" status=0
  rm -rf "$dir"
  mkdir -p "$dir/corpus"
  cp fuzz/corpus/"$target"/* "$dir/corpus/"
  local flags=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
               -artifact_prefix="$dir/")
  [[ -f fuzz/$target.dict ]] && flags+=(-dict="$PWD/fuzz/$target.dict")
  # The command line prints answers and one error line per refused input: noise in the log
  # (libFuzzer and the sanitizers still report on a copy of stderr).
  [[ $target == cli ]] && flags+=(-close_fd_mask=3)
  local extra=()
  read -r -a extra <<< "${CFID_FUZZ_FLAGS:-}"
  flags+=("${extra[@]}")
  "build-asan/fuzz/${target}_fuzzer" "${flags[@]}" "$dir/corpus" > "$dir/log" 2>&1 || status=$?
  local execs rate last cov ft findings
  execs=$(sed -n 's/^stat::number_of_executed_units: //p' "$dir/log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: //p' "$dir/log")
  last=$(grep -E '^#[0-9]+.* cov: ' "$dir/log" | tail -n 1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<< "$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<< "$last")
  findings=$(find "$dir" -maxdepth 1 -regex '.*/\(crash\|leak\|timeout\|oom\)-.*' | wc -l)
  printf '%-16s %10s execs %7s exec/s  cov %5s  ft %6s  corpus %5s  crashes %s\n' "$target" \
    "${execs:-?}" "${rate:-?}" "${cov:-?}" "${ft:-?}" "$(ls "$dir/corpus" | wc -l)" "$findings" > "$dir/summary"
  if [[ $status -ne 0 || $findings -ne 0 ]]; then
    {
      echo "$target: fuzzer exited with status $status; log: $dir/log"
      grep -E 'ERROR|SUMMARY|runtime error|Test unit written|refusal message' "$dir/log" | head -n 20 || true
    } >> "$dir/summary"
    return 1
  fi
}

mkdir -p "$out"
for target in "${targets[@]}"; do
  while [[ $(jobs -rp | wc -l) -ge $jobs ]]; do wait -n || true; done
  { run_target "$target" && echo 0 || echo 1; } > "$out/$target.status" &
done
wait
failed=0
for target in "${targets[@]}"; do
  cat "$out/$target/summary" 2> /dev/null || echo "$target: did not run to its summary (see $out/$target)"
  [[ $(cat "$out/$target.status") == 0 ]] || failed=1
done
exit "$failed"
