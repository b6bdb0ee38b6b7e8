#!/usr/bin/env python3
"""Scores `cfid identify` output against a truth file, as `cfid evaluate` does (docs/evaluation.md).

Usage: scripts/calibration.py IDENTIFY.jsonl TRUTH.csv [--json]

IDENTIFY.jsonl is the JSON Lines of `cfid identify ... --input readings.csv` (any version of cfid:
the records need `index`, `case`, `best` and `hypotheses` with `name` and `confidence`), TRUTH.csv
the `truth.csv` of `cfid simulate`. Prints top-1 accuracy, the expected calibration error of the
best formation's confidence over 10 equal-width bins, the mean log loss of the true formation
(confidences below 1e-15 count as 1e-15) and the precision of the answers of case `unique`, over
all readings. Readings whose answer has no confidence are left out of the ECE and the log loss, as
in `cfid evaluate`. An independent implementation, to check cfid's and to score older versions.
"""

import csv
import json
import math
import sys

BINS = 10
FLOOR = 1e-15


def fail(message):
    sys.stderr.write("calibration.py: error: " + message + "\n")
    sys.exit(2)


def main(argv):
    args = [a for a in argv[1:] if a != "--json"]
    if len(args) != 2:
        fail("usage: calibration.py IDENTIFY.jsonl TRUTH.csv [--json]")
    try:
        with open(args[1], newline="") as f:
            truth = [row["name"] for row in csv.DictReader(f)]
        with open(args[0]) as f:
            records = [json.loads(line) for line in f if line.strip()]
    except (OSError, KeyError, ValueError) as e:
        fail(str(e))
    if len(records) != len(truth):
        fail("%d records but %d truth rows" % (len(records), len(truth)))
    correct = unique = unique_correct = 0
    bins = [[0, 0, 0.0] for _ in range(BINS)]  # readings, correct, confidence sum
    losses = []
    for r in records:
        name = truth[r["index"]]
        right = r["best"] == name
        correct += right
        if r["case"] == "unique":
            unique += 1
            unique_correct += right
        best = r["hypotheses"][0]["confidence"]
        if best is not None:
            b = min(BINS - 1, int(best * BINS))
            bins[b][0] += 1
            bins[b][1] += right
            bins[b][2] += best
        for h in r["hypotheses"]:
            if h["name"] == name and h["confidence"] is not None:
                losses.append(-math.log(max(h["confidence"], FLOOR)))
    binned = sum(b[0] for b in bins)
    ece = sum(b[0] / binned * abs(b[1] / b[0] - b[2] / b[0]) for b in bins if b[0]) if binned else 0.0
    out = {
        "readings": len(records),
        "accuracy": correct / len(records) if records else 0.0,
        "expected_calibration_error": ece,
        "calibrated_readings": binned,
        "log_loss": sum(losses) / len(losses) if losses else 0.0,
        "unique": unique,
        "unique_precision": unique_correct / unique if unique else 1.0,
    }
    if "--json" in argv:
        print(json.dumps(out))
    else:
        print("readings %(readings)d  top-1 %(accuracy).4f  ECE %(expected_calibration_error).4f  "
              "log loss %(log_loss).4f  unique %(unique)d  precision %(unique_precision).4f" % out)


if __name__ == "__main__":
    main(sys.argv)
