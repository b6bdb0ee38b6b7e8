#!/usr/bin/env python3
"""How right and how calibrated cfid is on simulated readings, as two plots: the confusion matrix
(true formation against the answer) and the reliability diagram (accuracy against confidence,
over all readings, the ambiguous ones included).

    PYTHONPATH=build/python python3 python/examples/plot_evaluation.py \\
        examples/paper/hypotheses.json examples/evaluation/plate/sensor-uniform.json OUT_DIR

writes OUT_DIR/confusion.png and OUT_DIR/reliability.png and prints the scores.
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt
import numpy as np

import cfid


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("hypotheses", help="cfid-hypotheses/1 file")
    parser.add_argument("sensor", help="cfid-sensor/1 file")
    parser.add_argument("out", type=pathlib.Path, help="folder for the plots")
    parser.add_argument("--trials", type=int, default=2000, help="simulated readings")
    parser.add_argument("--method", default="specific", choices=["specific", "paper"])
    args = parser.parse_args()

    hypotheses = cfid.load_hypotheses(args.hypotheses)
    sensor = cfid.load_sensor(args.sensor)
    library = cfid.compile_library(hypotheses)
    simulated = cfid.simulate(hypotheses, sensor, trials=args.trials, seed=1)
    truth = [hypotheses[k].name for k in simulated["formation"]]
    scores = cfid.evaluate(library, sensor, simulated["readings"], truth, noise_free=simulated["noise_free"],
                           method=args.method)
    args.out.mkdir(parents=True, exist_ok=True)

    # Generated names run to 200 characters: their short labels where they have them.
    names = [label or name for name, label in zip(scores["names"], scores["labels"])]
    confusion = np.array(scores["confusion"], dtype=float)
    rows = confusion / np.maximum(confusion.sum(axis=1, keepdims=True), 1)
    fig, ax = plt.subplots(figsize=(1 + 0.6 * len(names), 1 + 0.6 * len(names)))
    ax.imshow(rows, cmap="Blues", vmin=0, vmax=1)
    ax.set_xticks(range(len(names)), names, rotation=90)
    ax.set_yticks(range(len(names)), names)
    ax.set_xlabel("answer")
    ax.set_ylabel("true formation")
    for (t, p), count in np.ndenumerate(confusion):
        if count:
            ax.text(p, t, int(count), ha="center", va="center", color="white" if rows[t, p] > 0.5 else "black",
                    fontsize=7)
    ax.set_title(f"{args.method}: accuracy {scores['pose']['all']['accuracy']:.3f}")
    fig.tight_layout()
    fig.savefig(args.out / "confusion.png", dpi=120)

    bins = [b for b in scores["pose"]["all"]["bins"] if b["readings"] > 0]
    confidence = [b["confidence_sum"] / b["readings"] for b in bins]
    accuracy = [b["correct"] / b["readings"] for b in bins]
    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    ax.plot([0, 1], [0, 1], color="grey", linestyle=":", label="calibrated")
    ax.plot(confidence, accuracy, marker="o", label=args.method)
    for c, a, b in zip(confidence, accuracy, bins):
        ax.annotate(str(b["readings"]), (c, a), textcoords="offset points", xytext=(4, -10), fontsize=7)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_xlabel("confidence of the answer (bin mean)")
    ax.set_ylabel("share right")
    ax.set_title(f"ECE {scores['pose']['all']['expected_calibration_error']:.3f}, all readings")
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(args.out / "reliability.png", dpi=120)

    all_readings = scores["pose"]["all"]
    print(f"{len(truth)} readings: accuracy {all_readings['accuracy']:.4f}, "
          f"unique precision {all_readings['unique_precision']:.4f}, "
          f"ECE {all_readings['expected_calibration_error']:.4f}; wrote {args.out}/confusion.png and "
          f"{args.out}/reliability.png")


if __name__ == "__main__":
    main()
