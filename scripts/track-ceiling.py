#!/usr/bin/env python3
"""How well any filter over the specific method's model could name a simulated sequence: the
answer of an oracle that knows when every switch happened (docs/results.md, "Tracking a stream").

    PYTHONPATH=build/python python3 scripts/track-ceiling.py LIB SENSOR SEQUENCE_DIR [--caps 1,10,50,0]

SEQUENCE_DIR holds the readings.csv and truth.csv of `cfid simulate --trajectory`. For reading t
of a dwell that started at s (from truth.csv), the oracle takes the mean of the last
m = min(t - s + 1, cap) readings of that dwell (cap 0: the whole dwell so far) and names the most
probable formation given the mean under noise Σ/m, with every formation equally likely: one
single-reading identification of √m times the mean under noise Σ (the model is invariant under
scaling, docs/tracking.md, "The window"). The mean of m readings is close to Gaussian whatever
the sensor's noise, so a sensor with uniform noise (`bounds`) is taken as Gaussian of the same
covariance (standard deviations bounds/√3), as the tracker's window does. Loads drift within a
dwell, but each cone is convex, so the mean of a dwell's loads is a load of its formation.

Prints, per cap, the accuracy on settled readings (at least 50 after a switch, as `cfid evaluate
--track` scores them) and on all readings, per formation and per feature set (the name before
`@`). No causal filter that uses the same model, knowing only the readings, should do better on
settled readings than the whole-dwell oracle does.
"""

import argparse
import csv
import json
import math
import os
import sys
import tempfile

import numpy as np

import cfid

SETTLED = 50


def fail(message):
    sys.stderr.write("track-ceiling.py: error: " + message + "\n")
    sys.exit(2)


def gaussian_sensor(path):
    """The sensor file itself if it gives sigma, else a temporary copy with sigma = bounds/√3."""
    with open(path) as f:
        sensor = json.load(f)  # a malformed file raises ValueError, reported by main
    if "sigma" in sensor:
        return cfid.load_sensor(path)
    if "bounds" not in sensor:
        fail(path + ": a sensor with bounds_C and no sigma is not supported here")
    sensor["sigma"] = [b / math.sqrt(3) for b in sensor["bounds"]]
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(sensor, f)
    try:
        return cfid.load_sensor(f.name)
    finally:
        os.unlink(f.name)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("library", help="cfid library file")
    parser.add_argument("sensor", help="cfid-sensor/1 file")
    parser.add_argument("sequence", help="folder with readings.csv and truth.csv")
    parser.add_argument("--caps", default="1,10,50,0", help="window caps, 0 for the whole dwell")
    args = parser.parse_args()
    try:
        caps = [int(c) for c in args.caps.split(",")]
    except ValueError:
        fail("--caps: expected integers separated by commas, got " + args.caps)
    if any(c < 0 for c in caps):
        fail("--caps: a cap is at least 0")

    try:
        identifier = cfid.Identifier(cfid.Library.load(args.library), gaussian_sensor(args.sensor))
        readings = np.loadtxt(os.path.join(args.sequence, "readings.csv"), delimiter=",", skiprows=1, ndmin=2)
        with open(os.path.join(args.sequence, "truth.csv"), newline="") as f:
            truth = [row["name"] for row in csv.DictReader(f)]
    except (cfid.Error, OSError, ValueError, KeyError) as e:
        fail(str(e))
    names = list(identifier.names)
    if readings.shape[1:] != (6,):
        fail("readings.csv: expected 6 columns, got %d" % readings.shape[1])
    if len(truth) != len(readings):
        fail("readings.csv has %d readings and truth.csv %d rows" % (len(readings), len(truth)))

    count = len(truth)
    start = np.zeros(count, dtype=int)
    for t in range(1, count):
        start[t] = start[t - 1] if truth[t] == truth[t - 1] else t
    settled = np.arange(count) - start >= SETTLED
    sums = np.vstack([np.zeros(6), np.cumsum(readings, axis=0)])
    feature = lambda name: name.split("@")[0]
    truth_features = [feature(name) for name in truth]
    feature_names = sorted(set(feature(name) for name in names))
    members = np.array([[feature(name) == f for name in names] for f in feature_names], dtype=float)

    print("| cap | settled, formation | all, formation | settled, feature set | all, feature set |")
    print("|---|---|---|---|---|")
    for cap in caps:
        m = np.arange(count) - start + 1
        if cap > 0:
            m = np.minimum(m, cap)
        scaled = (sums[np.arange(count) + 1] - sums[np.arange(count) + 1 - m]) / np.sqrt(m)[:, None]
        confidence = np.nan_to_num(identifier.confidences(scaled), nan=0.0)
        best = [names[i] for i in np.argmax(confidence, axis=1)]
        best_feature = [feature_names[i] for i in np.argmax(confidence @ members.T, axis=1)]
        right = np.array([b == t for b, t in zip(best, truth)])
        right_feature = np.array([b == t for b, t in zip(best_feature, truth_features)])
        print("| %s | %.4f | %.4f | %.4f | %.4f |" % (cap if cap else "whole dwell", right[settled].mean(),
              right.mean(), right_feature[settled].mean(), right_feature.mean()))


if __name__ == "__main__":
    main()
