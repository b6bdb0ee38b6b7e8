#!/usr/bin/env python3
"""Plots the identify cost per reading against the number of formations from a Google Benchmark
JSON run of cfid_identify_bench's BM_IdentifyScale (scripts/bench-scale.sh writes one): each
method with and without pruning, log-log, drawn by plotting.

Usage: scripts/plot-scale.py SCALE.json OUT.svg   (or OUT.png)
"""
import sys

import plotting

SERIES = (("specific", "pruned", "specific, pruned"), ("specific", "every_field", "specific, every field"),
          ("paper", "pruned", "paper, pruned"), ("paper", "every_field", "paper, every field"))


def fail(message):
    plotting.fail("plot-scale", message)


def load(path):
    """(method, mode) -> sorted [(formations, microseconds per reading)]."""
    run = plotting.load_json(path, "plot-scale")
    points = {}
    for b in run.get("benchmarks", []) if isinstance(run, dict) else []:
        parts = b.get("name", "").split("/")
        if len(parts) < 4 or parts[0] != "BM_IdentifyScale" or b.get("run_type") == "aggregate":
            continue
        if b.get("time_unit") != "us" or not isinstance(b.get("formations"), (int, float)):
            fail(f"{path}: {b.get('name')}: no time in us or no formations counter")
        points.setdefault((parts[2], parts[3]), []).append((int(b["formations"]), float(b["cpu_time"])))
    if not points:
        fail(f"{path}: no BM_IdentifyScale results")
    return {key: sorted(value) for key, value in points.items()}


def main():
    if len(sys.argv) != 3 or not sys.argv[2].endswith((".svg", ".png")):
        fail("usage: plot-scale.py SCALE.json OUT.svg|OUT.png")
    points = load(sys.argv[1])
    out = sys.argv[2]
    blocks, plots = [], []
    for i, (method, mode, title) in enumerate(SERIES):
        if (method, mode) not in points:
            continue
        rows = "\n".join("%d %g" % p for p in points[(method, mode)])
        blocks.append(f"$d{i} << EOD\n{rows}\nEOD")
        style = "lw 2" if mode == "pruned" else "dt 2"
        plots.append(f'$d{i} using 1:2 with linespoints pt {7 + 2 * i} {style} title "{title}"')
    script = f"""
set terminal {plotting.terminal(out)} font 'sans,11'
set title 'cfid identify: CPU time per reading against the number of formations (one core)'
set xlabel 'formations in the library'
set ylabel 'microseconds per reading'
set logscale xy
set key top left
set grid
{chr(10).join(blocks)}
plot {", ".join(plots)}
"""
    plotting.draw(script, out, "plot-scale")


if __name__ == "__main__":
    main()
