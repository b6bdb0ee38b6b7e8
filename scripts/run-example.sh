#!/usr/bin/env bash
# Sets everything up from a clean clone and runs cfid on the bundled example, the paper's
# rectangular peg on a plate (examples/paper/): compiles its nine contact formations to exact face
# forms (a line per formation: its sizes), then identifies the two readings of the paper's
# Table 1 (one JSON line each).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh >/dev/null
example=examples/paper
out=build/example
mkdir -p "$out"
set -x
build/cfid compile "$example/hypotheses.json" -o "$out/paper.cfidlib"
build/cfid inspect "$out/paper.cfidlib" --format summary
build/cfid identify "$out/paper.cfidlib" --sensor "$example/sensor-face-face.json" \
  --input "$example/reading-face-face.csv"
build/cfid identify "$out/paper.cfidlib" --sensor "$example/sensor-vertex-face.json" \
  --input "$example/reading-vertex-face.csv"
