#!/usr/bin/env bash
# Reproduces the accuracy and calibration tables of docs/results.md: the hand-written evaluation
# sets and the hypotheses the bundled scenes generate, both noise models, three ways of sharing
# the load, both methods; then the peg on the floor alone and against each wall; then the paper
# method's tolerance sweep. Usage: scripts/evaluate.sh [TRIALS] [SEED] (defaults 2000 and 1).
# Libraries, readings and plots go to build/evaluation/.
set -euo pipefail
cd "$(dirname "$0")/.."
trials=${1:-2000}
seed=${2:-1}
scripts/build.sh >/dev/null
cfid=build/cfid
out=build/evaluation
mkdir -p "$out"

# name, hypotheses file, folder of the sensor files
"$cfid" hypothesize examples/scenes/block-on-plate.json -o "$out/block-on-plate.json" >/dev/null
"$cfid" hypothesize examples/scenes/peg-in-hole.json -o "$out/peg-in-hole-61.json" >/dev/null
sets=("plate examples/paper/hypotheses.json examples/evaluation/plate"
      "peg-in-hole examples/evaluation/peg-in-hole/hypotheses.json examples/evaluation/peg-in-hole"
      "block-on-plate-generated $out/block-on-plate.json examples/evaluation/plate"
      "peg-in-hole-generated $out/peg-in-hole-61.json examples/evaluation/peg-in-hole")
# The default sharing the priors were chosen on, and two they were not.
sharings=("dominant,dirichlet:1,dirichlet:4" "dirichlet:0.3" "dominant,dirichlet:2,dirichlet:2")

# One table row from `cfid evaluate --json`.
row() {
  python3 -c '
import json, sys
e = json.load(sys.stdin)
p, f = e["scores"]["pose"]["all"], e["scores"]["formation"]["all"]
# The log loss over the readings whose truth has a confidence: all of them with the specific
# method, only the Monte Carlo candidates of case several with the paper method.
loss = "%.3f" % p["log_loss"]
if p["log_loss_readings"] != e["readings"]:
    loss += " (%d)" % p["log_loss_readings"]
print("%d | %.4f | %.4f | %.4f | %.4f | %s | %d | %.4f | %.0f" % (
    e["readings"], p["accuracy"], f["accuracy"], p["expected_calibration_error"],
    f["expected_calibration_error"], loss, p["unique"], p["unique_precision"],
    e["readings_per_second"]))'
}

echo "Over all readings, the ambiguous ones included (seed $seed):"
echo
echo "| set | noise | load sharing | method | readings | top-1 | top-1 formation | ECE | ECE formation | log loss | unique | unique precision | readings/s |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for entry in "${sets[@]}"; do
  read -r name hypotheses folder <<<"$entry"
  "$cfid" compile "$hypotheses" -o "$out/$name.cfidlib" >/dev/null 2>&1
  for noise in uniform gaussian; do
    sensor="$folder/sensor-$noise.json"
    for sharing in "${sharings[@]}"; do
      data="$out/$name-$noise-${sharing//[:,]/_}"
      "$cfid" simulate "$hypotheses" --sensor "$sensor" --trials "$trials" --seed "$seed" \
        --load-sharing "$sharing" -o "$data" >/dev/null
      for method in specific paper; do
        plot=()
        if [ "$sharing" = "${sharings[0]}" ]; then plot=(--plot "$data/confusion-$method.svg"); fi
        line=$("$cfid" evaluate "$out/$name.cfidlib" --sensor "$sensor" --input "$data/readings.csv" \
                 --truth "$data/truth.csv" --method "$method" --json "${plot[@]}" | row)
        echo "| $name | $noise | $sharing | $method | $line |"
      done
    done
  done
done

echo
echo "The generated peg-in-hole formations at the nominal pose that touch the floor (the peg on the"
echo "floor alone, and on the floor against each wall), each drawn alone with the load spread over"
echo "its contacts (dirichlet:4) and identified among all 61 formations, method specific: the share"
echo "named as the formation drawn, and the share whose best formation touches the same walls (none"
echo "for the floor alone)."
echo
echo "| formation | noise | named right | its walls named |"
echo "|---|---|---|---|"
python3 -c '
import json, sys
for h in json.load(open(sys.argv[1]))["hypotheses"]:
    if h["name"].endswith("@o0") and "floor" in h["name"] and len(h["contacts"]) <= 8:
        print(h["name"])' "$out/peg-in-hole-61.json" | while read -r formation; do
  for noise in uniform gaussian; do
    sensor=examples/evaluation/peg-in-hole/sensor-$noise.json
    sim="$out/floor-and-walls-sim"
    "$cfid" simulate "$out/peg-in-hole-61.json" --sensor "$sensor" --trials "$trials" --seed "$seed" \
      --formation "$formation" --load-sharing dirichlet:4 -o "$sim" >/dev/null
    "$cfid" identify "$out/peg-in-hole-generated.cfidlib" --sensor "$sensor" --input "$sim/readings.csv" \
      >"$sim/identify.jsonl"
    shares=$(python3 -c '
import json, re, sys
walls = lambda name: set(re.findall(r"wall_\w+", name))
best = [json.loads(line)["best"] for line in open(sys.argv[2])]
print("%.4f | %.4f" % (sum(b == sys.argv[1] for b in best) / len(best),
                       sum(walls(b) == walls(sys.argv[1]) for b in best) / len(best)))' "$formation" "$sim/identify.jsonl")
    echo "| $formation | $noise | $shares |"
  done
done

echo
echo "Paper method, top-1 on the readings that are not inherently ambiguous, by tolerance"
echo "(the hand-written sets, the default load sharing):"
echo
tolerances=(1e-6 1 1.5 2 2.5 3 4)
printf "| set | noise |"; printf " %s |" "${tolerances[@]}"; echo
printf "|---|---|"; printf -- "---|%.0s" "${tolerances[@]}"; echo
for entry in "${sets[@]:0:2}"; do
  read -r name hypotheses folder <<<"$entry"
  for noise in uniform gaussian; do
    data="$out/$name-$noise-${sharings[0]//[:,]/_}"
    printf "| %s | %s |" "$name" "$noise"
    for t in "${tolerances[@]}"; do
      "$cfid" evaluate "$out/$name.cfidlib" --sensor "$folder/sensor-$noise.json" \
        --input "$data/readings.csv" --truth "$data/truth.csv" --method paper --tolerance "$t" |
        awk '/^top-1 on the rest/ {printf " %s |", $5}'
    done
    echo
  done
done
