#!/usr/bin/env bash
# Reproduces the accuracy tables of docs/results.md: both evaluation sets, both noise models, both
# methods, and the paper method's tolerance sweep. Usage: scripts/evaluate.sh [TRIALS] [SEED]
# (defaults 2000 and 1). Confusion-matrix plots go to build/evaluation/.
set -euo pipefail
cd "$(dirname "$0")/.."
trials=${1:-2000}
seed=${2:-1}
scripts/build.sh >/dev/null
out=build/evaluation
mkdir -p "$out"

# set name, hypotheses file, folder of the sensor files
sets=("plate examples/paper/hypotheses.json examples/evaluation/plate"
      "peg-in-hole examples/evaluation/peg-in-hole/hypotheses.json examples/evaluation/peg-in-hole")

# One table row from `cfid evaluate` text output: overall, ambiguous share, the rest.
row() {
  awk '/^top-1 accuracy/ {a=$3 " " $4} /^inherently ambiguous/ {b=$3} /^top-1 on the rest/ {c=$5 " " $6}
       /^method/ {r=substr($9, 2)} END {printf "%s | %s | %s | %.0f", a, b, c, r}'
}

echo "| set | noise | method | top-1 | ambiguous share | top-1 on the rest | readings/s |"
echo "|---|---|---|---|---|---|---|"
for entry in "${sets[@]}"; do
  read -r name hypotheses folder <<<"$entry"
  build/cfid compile "$hypotheses" -o "$out/$name.cfidlib" >/dev/null
  for noise in uniform gaussian; do
    sensor="$folder/sensor-$noise.json"
    data="$out/$name-$noise"
    build/cfid simulate "$hypotheses" --sensor "$sensor" --trials "$trials" --seed "$seed" -o "$data" >/dev/null
    for method in specific paper; do
      line=$(build/cfid evaluate "$out/$name.cfidlib" --sensor "$sensor" --input "$data/readings.csv" \
               --truth "$data/truth.csv" --method "$method" --plot "$data/confusion-$method.svg" | row)
      echo "| $name | $noise | $method | $line |"
    done
  done
done

echo
echo "Paper method, top-1 on the readings that are not inherently ambiguous, by tolerance:"
echo
tolerances=(1e-6 1 1.5 2 2.5 3 4)
printf "| set | noise |"; printf " %s |" "${tolerances[@]}"; echo
printf "|---|---|"; printf -- "---|%.0s" "${tolerances[@]}"; echo
for entry in "${sets[@]}"; do
  read -r name hypotheses folder <<<"$entry"
  for noise in uniform gaussian; do
    data="$out/$name-$noise"
    printf "| %s | %s |" "$name" "$noise"
    for t in "${tolerances[@]}"; do
      build/cfid evaluate "$out/$name.cfidlib" --sensor "$folder/sensor-$noise.json" \
        --input "$data/readings.csv" --truth "$data/truth.csv" --method paper --tolerance "$t" |
        awk '/^top-1 on the rest/ {printf " %s |", $5}'
    done
    echo
  done
done
