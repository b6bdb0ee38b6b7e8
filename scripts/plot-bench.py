#!/usr/bin/env python3
"""Plots `cfid bench --json` output: ns per sample against the number of face-form rows, the
face-form kernel beside each LP and the measured FMA limit, log scales, drawn by gnuplot.

Usage: scripts/plot-bench.py BENCH.json OUT.svg   (or OUT.png)
"""
import json
import subprocess
import sys


def main():
    if len(sys.argv) != 3 or not sys.argv[2].endswith((".svg", ".png")):
        sys.exit("usage: plot-bench.py BENCH.json OUT.svg|OUT.png")
    with open(sys.argv[1]) as f:
        bench = json.load(f)
    if bench.get("format") != "cfid-bench/1":
        sys.exit(sys.argv[1] + ": not cfid bench --json output (format cfid-bench/1)")
    cones = sorted(bench["cones"], key=lambda c: c["rows"])
    rows = "\n".join(
        "%d %g %g %g %g %g" % (c["rows"], c["kernel_ns_per_sample"], c["plain_loop_ns_per_sample"],
                               c["cddlib_lp_us_per_sample"] * 1e3, c["glpk_lp_us_per_sample"] * 1e3,
                               c["fma_limit_ns_per_sample"])
        for c in cones)
    terminal = "svg size 800,560" if sys.argv[2].endswith(".svg") else "pngcairo size 800,560"
    script = f"""
set terminal {terminal} font 'sans,11'
set output '{sys.argv[2]}'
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
    subprocess.run(["gnuplot"], input=script, text=True, check=True)


if __name__ == "__main__":
    main()
