#!/usr/bin/env python3
"""Plots `cfid bench --json` output: ns per sample against the number of face-form rows, the
face-form kernel beside each LP and the measured FMA limit, log scales, drawn by gnuplot.

Usage: scripts/plot-bench.py BENCH.json OUT.svg   (or OUT.png)
"""
import json
import os
import subprocess
import sys
import tempfile

FIELDS = ("rows", "kernel_ns_per_sample", "plain_loop_ns_per_sample", "cddlib_lp_us_per_sample",
          "glpk_lp_us_per_sample", "fma_limit_ns_per_sample")


def fail(message):
    sys.exit("plot-bench: error: " + message)


def load(path):
    try:
        with open(path) as f:
            bench = json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: {e}")
    if not isinstance(bench, dict) or bench.get("format") != "cfid-bench/1":
        fail(f"{path}: not cfid bench --json output (format cfid-bench/1)")
    cones = bench.get("cones")
    if not isinstance(cones, list) or not cones:
        fail(f"{path}: no cones")
    for i, c in enumerate(cones):
        for key in FIELDS:
            value = c.get(key) if isinstance(c, dict) else None
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not value > 0:
                fail(f"{path}: cones[{i}].{key}: not a positive number")
    if not isinstance(bench.get("fma_gflops"), (int, float)):
        fail(f"{path}: fma_gflops: not a number")
    return bench


def main():
    if len(sys.argv) != 3 or not sys.argv[2].endswith((".svg", ".png")):
        fail("usage: plot-bench.py BENCH.json OUT.svg|OUT.png")
    bench = load(sys.argv[1])
    out = sys.argv[2]
    cones = sorted(bench["cones"], key=lambda c: c["rows"])
    rows = "\n".join(
        "%d %g %g %g %g %g" % (c["rows"], c["kernel_ns_per_sample"], c["plain_loop_ns_per_sample"],
                               c["cddlib_lp_us_per_sample"] * 1e3, c["glpk_lp_us_per_sample"] * 1e3,
                               c["fma_limit_ns_per_sample"])
        for c in cones)
    terminal = "svg size 800,560" if out.endswith(".svg") else "pngcairo size 800,560"
    # gnuplot writes to standard output; the picture is written beside OUT and renamed over it.
    script = f"""
set terminal {terminal} font 'sans,11'
set title 'cfid bench: one cone membership test per sample (FMA peak {bench["fma_gflops"]:.0f} GFLOP/s)'
set xlabel 'rows of the face form (inequalities + equalities)'
set ylabel 'ns per sample'
set logscale xy
set key top left
set grid
$d << EOD
{rows}
EOD
plot $d using 1:4 with linespoints pt 7 title "cddlib LP", \\
     $d using 1:5 with linespoints pt 5 title "GLPK LP (reused problem)", \\
     $d using 1:3 with linespoints pt 9 title "face form, plain loop", \\
     $d using 1:2 with linespoints pt 13 lw 2 title "face form, batched kernel", \\
     $d using 1:6 with lines dt 2 lw 2 title "FMA limit (12 flops per row)"
"""
    try:
        picture = subprocess.run(["gnuplot"], input=script.encode(), capture_output=True, check=True).stdout
    except FileNotFoundError:
        fail("gnuplot is not installed (Debian: apt-get install gnuplot-nox)")
    except subprocess.CalledProcessError as e:
        lines = e.stderr.decode(errors="replace").strip().splitlines()
        fail("gnuplot failed" + (": " + lines[-1] if lines else ""))
    if not picture:
        fail("gnuplot drew nothing")
    folder = os.path.dirname(os.path.abspath(out))
    try:
        with tempfile.NamedTemporaryFile(dir=folder, delete=False, suffix=".tmp") as f:
            f.write(picture)
        os.replace(f.name, out)
    except OSError as e:
        fail(f"{out}: {e}")


if __name__ == "__main__":
    main()
