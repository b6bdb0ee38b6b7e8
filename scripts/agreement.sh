#!/usr/bin/env bash
# The agreement campaigns of issue 14 at its sizes (docs/results.md, "Agreement campaigns"):
# 10,000 random cones compiled by the certified route and by the exact double description,
# 10^6 readings tested by the face form and by cddlib's LP, 10^5 NNLS and least-distance problems
# against an enumeration of active sets. On one core, niced (about 40 minutes in all); each
# campaign's log goes to build/agreement/, each disagreeing case to build/agreement/failures/.
# Usage: scripts/agreement.sh [compile|membership|nnls ...] (default: all three); the exit status
# is nonzero if any campaign found a disagreement, failed, or ran out of its time budget.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh >/dev/null
out=build/agreement
mkdir -p "$out"
campaigns=("$@")
[ ${#campaigns[@]} -gt 0 ] || campaigns=(compile membership nnls)
declare -A count=([compile]=10000 [membership]=1000000 [nnls]=100000)
declare -A budget=([compile]=3000 [membership]=1800 [nnls]=1800)
status=0
for c in "${campaigns[@]}"; do
  [ -n "${count[$c]:-}" ] || { echo "agreement.sh: unknown campaign $c" >&2; exit 2; }
  nice -n 10 build/bench/cfid_agreement "$c" --count "${count[$c]}" --seed 1 \
    --budget "${budget[$c]}" --out "$out/failures" | tee "$out/$c.log" || status=1
done
exit $status
