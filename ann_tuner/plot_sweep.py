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


# The y axis spans at least this share of the largest |value| (or MIN_SPAN where every value is
# 0): a difference of 0.1 mm between two means must not fill the axis as if it were a trend.
MIN_RELATIVE_SPAN = 0.1
MIN_SPAN = 1e-3


def y_limits(lo, hi):
    """(bottom, top) holding every band, at least MIN_RELATIVE_SPAN of the largest |value| wide."""
    bottom, top = min(lo), max(hi)
    span = max(top - bottom, MIN_RELATIVE_SPAN * max(abs(bottom), abs(top)), MIN_SPAN)
    middle = 0.5 * (bottom + top)
    return middle - 0.55 * span, middle + 0.55 * span


def why_no_numbers(folder):
    """The runs' statuses from results.csv, as a reason a metric has no numbers ('' if unknown)."""
    path = os.path.join(folder, "results.csv")
    if not os.path.isfile(path):
        return ""
    with open(path, newline="") as f:
        statuses = [r.get("status", "") for r in csv.DictReader(f)]
    if not statuses:
        return "no run has finished"
    counts = {}
    for st in statuses:
        counts[st] = counts.get(st, 0) + 1
    text = ", ".join(f"{n} {st}" for st, n in sorted(counts.items()))
    if set(counts) == {"no_passage"}:
        return f"every run ended no_passage ({text}): the object never passed the obstacle, so there is no l or delta"
    return f"the runs: {text}"


def plot(rows, keys, metric, out, title=""):
    """One figure of metric against keys[0] into out; False when no row has a number for it."""
    fig = figure(rows, keys, metric, title)
    if fig is None:
        return False
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return True


def figure(rows, keys, metric, title=""):
    """The figure of metric against keys[0], or None when no row has a number for it."""
    mean_col, ci_col = metric + ".mean", metric + ".ci95"
    if not rows or mean_col not in rows[0]:
        return None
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
    all_lo, all_hi = [], []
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
        all_lo += lo
        all_hi += hi
        ax.plot(xs, ys, marker="o", label=label)
        ax.fill_between(xs, lo, hi, alpha=0.2)
    if not all_lo:  # the column is there, every mean empty
        plt.close(fig)
        return None
    ax.set_ylim(*y_limits(all_lo, all_hi))
    ax.set_title(title or f"{metric} against {x_key}", fontsize=10)
    if not xs_numeric:
        ax.set_xticks(range(len(categories)), categories, rotation=20)
    ax.set_xlabel(x_key)
    ax.set_ylabel(metric + " (mean, 95 % interval)")
    ax.grid(True, alpha=0.3)
    if len(lines) > 1 or keys[1:]:
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    folder = argv[1]
    metrics = argv[2:] or DEFAULT_METRICS
    with open(os.path.join(folder, "sweep.json")) as f:
        sweep = json.load(f)
    keys = [g["key"] for g in sweep["grids"]]
    name = sweep.get("id") or sweep.get("name") or os.path.basename(os.path.normpath(folder))
    if not keys:
        print("shoal sweep: a sweep over seeds alone has nothing to plot against", file=sys.stderr)
        return 0
    with open(os.path.join(folder, "summary.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    os.makedirs(os.path.join(folder, "plots"), exist_ok=True)
    missing = []
    for metric in metrics:
        out = os.path.join(folder, "plots", metric.replace("/", "_") + ".png")
        if plot(rows, keys, metric, out, title=f"sweep {name}: {metric} against {keys[0]}"):
            print(f"plot: {out}")
        else:
            missing.append(metric)
    if missing:
        reason = why_no_numbers(folder)
        print("shoal sweep: no plot of " + ", ".join(missing) + ": summary.csv has no numbers for "
              + ("it" if len(missing) == 1 else "them") + (f" ({reason})" if reason else ""), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
