#!/usr/bin/env bash
# Identify latency against the number of formations (docs/results.md, "Scale"): the nine plate
# formations and the peg-in-hole scene's generated sets at resolutions 3 (61 formations), 7 (233)
# and 15 (1,345), compiled once into build/bench-scale/ (the 1,345 take minutes), then
# cfid_identify_bench's BM_IdentifyScale on one core (both methods, with and without pruning),
# its JSON and a log-log plot of CPU time per reading. Usage: scripts/bench-scale.sh [RESOLUTIONS...]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh >/dev/null
out=build/bench-scale
mkdir -p "$out"
resolutions=("$@")
[ ${#resolutions[@]} -gt 0 ] || resolutions=(3 7 15)
sensor=examples/evaluation/peg-in-hole/sensor-uniform.json
# A library this cfid cannot read (missing, or of an older format) is compiled again.
build/cfid inspect "$out/plate.cfidlib" >/dev/null 2>&1 || build/cfid compile examples/paper/hypotheses.json -o "$out/plate.cfidlib" >/dev/null
scale="$out/plate.cfidlib=examples/evaluation/plate/sensor-uniform.json"
for r in "${resolutions[@]}"; do
  library="$out/peg-in-hole-r$r.cfidlib"
  if ! build/cfid inspect "$library" >/dev/null 2>&1; then
    build/cfid hypothesize examples/scenes/peg-in-hole.json --resolution "$r" -o "$out/peg-in-hole-r$r.json"
    build/cfid compile "$out/peg-in-hole-r$r.json" -o "$library"
  fi
  scale="$scale;$library=$sensor"
done
CFID_BENCH_SCALE="$scale" taskset -c 0 build/bench/cfid_identify_bench --benchmark_filter=BM_IdentifyScale \
  --benchmark_out="$out/scale.json" --benchmark_out_format=json
scripts/plot-scale.py "$out/scale.json" "$out/scale.svg"
echo "wrote $out/scale.json and $out/scale.svg"
