#!/usr/bin/python3
"""Work-precision plot of `sprat bench accuracy`: one panel per problem, one
curve per scheme, wall time against trajectory error (log-log). A problem's
"floor" row (the reference rerun from positions moved by 1e-15 l: the
packing's own sensitivity) is drawn as a vertical dashed line: errors left
of it measure that sensitivity, not the scheme.

    validation/plot_workprecision.py OUT/workprecision.csv [-o OUT/workprecision.png]
"""
import argparse
import csv
import os
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("-o", "--out", help="PNG to write (an SVG is written next to it)")
    a = ap.parse_args()
    rows = list(csv.DictReader(open(a.csv)))
    problems = sorted({r["problem"] for r in rows})
    fig, axes = plt.subplots(1, len(problems), figsize=(6 * len(problems), 4.5), squeeze=False)
    for ax, problem in zip(axes[0], problems):
        curves = defaultdict(list)
        for r in rows:
            if r["problem"] == problem:
                curves[r["scheme"]].append((float(r["trajectory_error"]), float(r["seconds"])))
        floor = curves.pop("floor", None)
        if floor:
            ax.axvline(floor[0][0], color="grey", ls="--", label="sensitivity floor (1e-15 l)")
        for scheme, pts in sorted(curves.items()):
            pts.sort()
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=scheme)
        ax.set_xlabel("trajectory error / ℓ")
        ax.set_ylabel("wall time, s")
        ax.set_title(problem)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.tight_layout()
    out = a.out or os.path.join(os.path.dirname(a.csv), "workprecision.png")
    fig.savefig(out, dpi=120)
    fig.savefig(os.path.splitext(out)[0] + ".svg")
    print(out)


if __name__ == "__main__":
    main()
