#!/usr/bin/env bash
# Reproduces the choice of the specific method's prior parameters (docs/results.md, "Choosing the
# specific method's parameters"): every combination of the single-contact prior, the
# dominant-contact prior and the unloaded probability on the grid below, scored over all readings
# of the eight tuning sets (the four sets of scripts/evaluate.sh, both noise models, the default
# load sharing). Only the default sharing is used: the other two are held out.
# Usage: scripts/sweep-priors.sh [TRIALS] [SEED] (defaults 2000 and 1; runs scripts/evaluate.sh
# first, which makes the libraries and readings in build/evaluation/).
set -euo pipefail
cd "$(dirname "$0")/.."
trials=${1:-2000}
seed=${2:-1}
scripts/evaluate.sh "$trials" "$seed" >/dev/null
out=build/evaluation
sharing=dominant_dirichlet_1_dirichlet_4
names=(plate peg-in-hole block-on-plate-generated peg-in-hole-generated)

echo "Over all readings of the eight tuning sets ($trials readings each, seed $seed); ECE per set in the"
echo "order plate, peg-in-hole, block-on-plate generated, peg-in-hole generated, uniform then Gaussian:"
echo
echo "| single contact η₁ | dominant contact η₂ | unloaded q | worst ECE | mean ECE | worst unique precision | worst top-1 formation | ECE per set |"
echo "|---|---|---|---|---|---|---|---|"
for eta1 in 0.02 0.05 0.1; do
  for eta2 in 0.05 0.15 0.25; do
    for q in 0.005 0.02 0.05; do
      scores=()
      for name in "${names[@]}"; do
        case $name in plate | block-on-plate*) folder=examples/evaluation/plate ;;
                      *) folder=examples/evaluation/peg-in-hole ;; esac
        for noise in uniform gaussian; do
          data="$out/$name-$noise-$sharing"
          scores+=("$(build/cfid evaluate "$out/$name.cfidlib" --sensor "$folder/sensor-$noise.json" \
            --input "$data/readings.csv" --truth "$data/truth.csv" --single-contact-prior "$eta1" \
            --dominant-contact-prior "$eta2" --unloaded-probability "$q" --json |
            python3 -c 'import json, sys; p = json.load(sys.stdin)["scores"]
print(p["pose"]["all"]["expected_calibration_error"], p["pose"]["all"]["unique_precision"], p["formation"]["all"]["accuracy"])')")
        done
      done
      printf '%s\n' "${scores[@]}" | python3 -c '
import sys
rows = [list(map(float, line.split())) for line in sys.stdin]
ece = [r[0] for r in rows]
print("| %s | %s | %s | %.4f | %.4f | %.4f | %.4f | %s |" % (sys.argv[1], sys.argv[2], sys.argv[3], max(ece),
      sum(ece) / len(ece), min(r[1] for r in rows), min(r[2] for r in rows), " ".join("%.3f" % e for e in ece)))' \
        "$eta1" "$eta2" "$q"
    done
  done
done
