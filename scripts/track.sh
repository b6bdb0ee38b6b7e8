#!/usr/bin/env bash
# Reproduces the tracking table of docs/results.md: sequences from `cfid simulate --trajectory`
# (mean dwell 500 readings, light loads of 0.5-5 N so that single readings are often unclear)
# on the plate, the hand-written peg-in-hole set (both noise models) and the 61 generated peg
# formations, scored by `cfid evaluate --track` with the default tracker and with a lag of 20,
# each with the per-reading emission and windows of 5 and 10 readings (--window).
# Usage: scripts/track.sh [READINGS] [SEED] [WINDOWS] (defaults 20000, 3 and "1 5 10"). Files go
# to build/tracking/.
set -euo pipefail
cd "$(dirname "$0")/.."
readings=${1:-20000}
seed=${2:-3}
windows=${3:-1 5 10}
scripts/build.sh >/dev/null
cfid=build/cfid
out=build/tracking
mkdir -p "$out"
"$cfid" hypothesize examples/scenes/peg-in-hole.json -o "$out/peg-in-hole-61.json" >/dev/null
# name, hypotheses, sensor folder
sets=("plate examples/paper/hypotheses.json examples/evaluation/plate"
      "peg-in-hole examples/evaluation/peg-in-hole/hypotheses.json examples/evaluation/peg-in-hole"
      "peg-in-hole-generated $out/peg-in-hole-61.json examples/evaluation/peg-in-hole")
echo "| set | noise | lag | window | settled accuracy, tracked | single | error rate, tracked / single | median / p95 delay | missed | false switches per 10,000, tracked / single |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for entry in "${sets[@]}"; do
  read -r name hypotheses sensors <<<"$entry"
  library="$out/$name.cfidlib"
  "$cfid" inspect "$library" >/dev/null 2>&1 || "$cfid" compile "$hypotheses" -o "$library" >/dev/null 2>&1
  for noise in uniform gaussian; do
    [ "$name" = peg-in-hole-generated ] && [ "$noise" = gaussian ] && continue
    sequence="$out/$name-$noise"
    "$cfid" simulate "$hypotheses" --sensor "$sensors/sensor-$noise.json" -o "$sequence" --trajectory \
      --trials "$readings" --seed "$seed" --min-normal-force 0.5 --max-normal-force 5 >/dev/null
    for lag in 0 20; do
      for window in $windows; do
        "$cfid" evaluate "$library" --sensor "$sensors/sensor-$noise.json" --input "$sequence/readings.csv" \
          --truth "$sequence/truth.csv" --track --lag "$lag" --window "$window" --json |
          python3 -c '
import json, sys
e = json.load(sys.stdin)
t, s = e["tracked"]["pose"], e["single"]["pose"]
print("| %s | %s | %s | %s | %.4f | %.4f | %.4f / %.4f | %s / %s | %d/%d | %.1f / %.1f |" % (
    sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], t["settled_accuracy"], s["settled_accuracy"],
    t["settled_error_rate"], s["settled_error_rate"], t["median_delay"], t["p95_delay"],
    t["missed"], t["switches"], t["false_switches_per_10k"], s["false_switches_per_10k"]))' "$name" "$noise" "$lag" "$window"
      done
    done
  done
done
