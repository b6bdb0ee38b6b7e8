#!/usr/bin/env python3
"""Plots `cfid bench --json` output: ns per sample against the number of face-form rows, the
face-form kernel beside each LP and the measured FMA limit, log scales, drawn by plotting.

Usage: scripts/plot-bench.py BENCH.json OUT.svg   (or OUT.png)
"""
import sys

import plotting

FIELDS = ("rows", "kernel_ns_per_sample", "plain_loop_ns_per_sample", "cddlib_lp_us_per_sample",
          "glpk_lp_us_per_sample", "fma_limit_ns_per_sample")


def fail(message):
    plotting.fail("plot-bench", message)


def load(path):
    bench = plotting.load_json(path, "plot-bench")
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
    script = f"""
set terminal {plotting.terminal(out)} font 'sans,11'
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
    plotting.draw(script, out, "plot-bench")


if __name__ == "__main__":
    main()
