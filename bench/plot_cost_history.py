#!/usr/bin/env python3
"""Plots cost per iteration of the topology optimizers as SVG.

Input: the CSV that `topology_selection_bench --history-csv FILE` writes
(category, optimizer, iteration, evaluations, elapsed_s, current_cost,
best_cost). Output: one SVG with a panel per category; x is the topologies
evaluated so far, y the cost of the current topology (thin) and the best so
far (thick), one colour per optimizer. Plain SVG, no plotting library.
"""
import argparse
import csv
import math
from collections import defaultdict

COLOURS = {"hill climbing": "#1f77b4", "simulated annealing": "#d62728", "record hunt": "#2ca02c"}
W, H, PAD = 420, 260, 48


def panel(x0, y0, category, runs):
    out = []
    points = [(p[0], c) for rows in runs.values() for p in rows for c in (p[1], p[2]) if math.isfinite(c)]
    if not points:
        return out
    max_x = max(p[0] for p in points) or 1
    lo, hi = min(p[1] for p in points), max(p[1] for p in points)
    if hi == lo:
        hi = lo + 1

    def sx(x):
        return x0 + PAD + (W - 2 * PAD) * x / max_x

    def sy(y):
        return y0 + H - PAD + (2 * PAD - H) * (y - lo) / (hi - lo)

    out.append(f'<text x="{x0 + W / 2}" y="{y0 + 18}" text-anchor="middle" font-size="14">{category}</text>')
    out.append(f'<rect x="{x0 + PAD}" y="{y0 + PAD}" width="{W - 2 * PAD}" height="{H - 2 * PAD}" '
               'fill="none" stroke="#999"/>')
    for frac in (0, 0.5, 1):
        y = lo + frac * (hi - lo)
        out.append(f'<text x="{x0 + PAD - 4}" y="{sy(y) + 4}" text-anchor="end" font-size="10">{y:.2f}</text>')
    out.append(f'<text x="{x0 + W - PAD}" y="{y0 + H - PAD + 14}" text-anchor="end" font-size="10">'
               f'{max_x} evaluations</text>')
    for legend, (name, rows) in enumerate(sorted(runs.items())):
        colour = COLOURS.get(name, "#555")
        for index, width, dash in ((1, 1, "3,2"), (2, 2.5, "")):
            path = " ".join(f"{sx(p[0]):.1f},{sy(p[index]):.1f}" for p in rows if math.isfinite(p[index]))
            if path:
                out.append(f'<polyline points="{path}" fill="none" stroke="{colour}" stroke-width="{width}"'
                           + (f' stroke-dasharray="{dash}"' if dash else "") + "/>")
        out.append(f'<text x="{x0 + W - PAD - 4}" y="{y0 + PAD + 14 + 13 * legend}" text-anchor="end" '
                   f'font-size="11" fill="{colour}">{name}</text>')
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("csv")
    parser.add_argument("svg")
    args = parser.parse_args()
    data = defaultdict(lambda: defaultdict(list))
    with open(args.csv) as f:
        for row in csv.DictReader(f):
            if None in row.values():
                continue  # a line cut short by an interrupted run
            data[row["category"]][row["optimizer"]].append(
                (int(row["evaluations"]), float(row["current_cost"]), float(row["best_cost"])))
    columns = 2
    rows = (len(data) + columns - 1) // columns
    body = []
    for i, (category, runs) in enumerate(data.items()):
        body += panel((i % columns) * W, (i // columns) * H, category, runs)
    with open(args.svg, "w") as f:
        f.write(f'<svg xmlns="http://www.w3.org/2000/svg" width="{columns * W}" height="{rows * H}" '
                f'font-family="sans-serif">\n<rect width="100%" height="100%" fill="white"/>\n')
        f.write("\n".join(body))
        f.write("\n</svg>\n")


if __name__ == "__main__":
    main()
