#!/usr/bin/python3 -I
"""Plots of a sweep (`shoal sweep`, issue 14): each chosen metric's mean against the first grid
key, one line per value of the second (the other keys, if any, joined into the label), with the
95 % interval of the mean as a band. Reads SWEEP_DIR/sweep.json and summary.csv, writes
SWEEP_DIR/plots/<metric>.png and says which metrics it could not find.

    plot_sweep.py SWEEP_DIR [METRIC ...]
    (default metrics: delta clearance.object_obstacle_m tracking.rms_lateral_m localisation.rms_m)
"""
import csv
import json
import os
import sys

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DEFAULT_METRICS = ["delta", "clearance.object_obstacle_m", "tracking.rms_lateral_m", "localisation.rms_m"]


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def plot(rows, keys, metric, out):
    """One figure of metric against keys[0]; False when no row has the metric."""
    mean_col, ci_col = metric + ".mean", metric + ".ci95"
    if not rows or mean_col not in rows[0]:
        return False
    x_key = keys[0]
    xs_numeric = all(number(r[x_key]) is not None for r in rows)
    categories = []
    for r in rows:
        if r[x_key] not in categories:
            categories.append(r[x_key])
    lines = {}
    for r in rows:
        label = ", ".join(f"{k} = {r[k]}" for k in keys[1:]) or metric
        lines.setdefault(label, []).append(r)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for label, points in lines.items():
        xs, ys, lo, hi = [], [], [], []
        for r in points:
            y = number(r[mean_col])
            if y is None:
                continue
            ci = number(r.get(ci_col)) or 0.0
            xs.append(number(r[x_key]) if xs_numeric else categories.index(r[x_key]))
            ys.append(y)
            lo.append(y - ci)
            hi.append(y + ci)
        if not xs:
            continue
        ax.plot(xs, ys, marker="o", label=label)
        ax.fill_between(xs, lo, hi, alpha=0.2)
    if not xs_numeric:
        ax.set_xticks(range(len(categories)), categories, rotation=20)
    ax.set_xlabel(x_key)
    ax.set_ylabel(metric + " (mean, 95 % interval)")
    ax.grid(True, alpha=0.3)
    if len(lines) > 1 or keys[1:]:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return True


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    folder = argv[1]
    metrics = argv[2:] or DEFAULT_METRICS
    with open(os.path.join(folder, "sweep.json")) as f:
        keys = [g["key"] for g in json.load(f)["grids"]]
    if not keys:
        print("plot_sweep.py: a sweep over seeds alone has nothing to plot against", file=sys.stderr)
        return 0
    with open(os.path.join(folder, "summary.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    os.makedirs(os.path.join(folder, "plots"), exist_ok=True)
    missing = []
    for metric in metrics:
        out = os.path.join(folder, "plots", metric.replace("/", "_") + ".png")
        if plot(rows, keys, metric, out):
            print(f"plot: {out}")
        else:
            missing.append(metric)
    if missing:
        print("plot_sweep.py: no numbers for " + ", ".join(missing) + " in summary.csv", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
