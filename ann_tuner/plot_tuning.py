#!/usr/bin/python3 -I
"""The plots of a tuning folder (`shoal tune`, issue 12), from its summary.json, model.json and
predictions.csv; matplotlib (Debian python3-matplotlib), Agg, PNG at 150 dpi.

    ann_tuner/plot_tuning.py TUNING_DIR

fit.png             predicted against simulated l per subset, with R (the paper's Figure 5)
training_curve.png  training and validation MSE per epoch of the chosen network
sensitivity.png     Sobol first- and total-order indices with their bootstrap error
delta_map.png       predicted delta over the two most influential parameters, others at P_opt
Exit 0 when every plot is written, 1 when one failed (the others are still written).
"""
import csv
import json
import math
import os
import sys

sys.dont_write_bytecode = True

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DPI = 150


def pearson(x, y):
    n = len(x)
    if n < 2:
        return float("nan")
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    syy = sum((b - my) ** 2 for b in y)
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y))
    return sxy / math.sqrt(sxx * syy) if sxx > 0 and syy > 0 else float("nan")


def fit(folder, out):
    subsets = {}
    with open(os.path.join(folder, "predictions.csv"), newline="") as f:
        for row in csv.DictReader(f):
            s = subsets.setdefault(row["subset"], ([], []))
            s[0].append(float(row["l_simulated_m"]))
            s[1].append(float(row["l_predicted_m"]))
    names = [n for n in ("train", "validation", "test_split", "test_runs") if n in subsets]
    fig, axes = plt.subplots(1, len(names), figsize=(4 * len(names), 4), squeeze=False)
    for ax, name in zip(axes[0], names):
        sim, pred = subsets[name]
        lo, hi = min(sim + pred), max(sim + pred)
        pad = 0.05 * (hi - lo or 1.0)
        ax.plot([lo - pad, hi + pad], [lo - pad, hi + pad], "k--", lw=0.8)
        ax.scatter(sim, pred, s=14)
        ax.set_title(f"{name}: R = {pearson(sim, pred):.3f} (n = {len(sim)})")
        ax.set_xlabel("simulated l [m]")
        ax.set_ylabel("predicted l [m]")
    fig.tight_layout()
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def training_curve(model, out):
    curve = model["training"]["curve"]
    fig, ax = plt.subplots(figsize=(6, 4))
    epochs = range(1, len(curve["train_mse"]) + 1)
    ax.semilogy(epochs, curve["train_mse"], label="training")
    ax.semilogy(epochs, curve["validation_mse"], label="validation")
    best = model["training"]["epochs"]
    if best > 0:
        ax.axvline(best, color="k", ls=":", label=f"best epoch {best}")
    ax.set_xlabel("epoch")
    ax.set_ylabel("MSE (normalised l)")
    ax.set_title(f"h = {model['training']['hidden_units']}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def sensitivity(summary, out):
    rows = summary["sensitivity"]["indices"]
    names = [r["parameter"].replace("potentials.", "") for r in rows]
    x = range(len(rows))
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.bar([i - 0.2 for i in x], [r["first"] for r in rows], 0.4, yerr=[r["first_error"] for r in rows],
           label="first order S_i", capsize=2)
    ax.bar([i + 0.2 for i in x], [r["total"] for r in rows], 0.4, yerr=[r["total_error"] for r in rows],
           label="total order ST_i", capsize=2)
    ax.set_xticks(list(x))
    ax.set_xticklabels(names)
    ax.set_ylabel("Sobol index of l")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def delta_map(summary, out):
    m = summary["delta_map"]
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    (x0, x1), (y0, y1) = m["x_range"], m["y_range"]
    # delta_m[i][j]: i along x, j along y
    grid = [list(col) for col in zip(*m["delta_m"])]
    im = ax.imshow(grid, origin="lower", extent=[x0, x1, y0, y1], aspect="auto", cmap="viridis")
    fig.colorbar(im, ax=ax, label="predicted δ [m]")
    p = summary["p_opt"]
    ax.plot(p[m["x"]], p[m["y"]], "r*", ms=12, label="P_opt")
    ax.set_xlabel(m["x"])
    ax.set_ylabel(m["y"])
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=DPI)
    plt.close(fig)


def main(argv):
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    folder = argv[1]
    with open(os.path.join(folder, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(folder, "model.json")) as f:
        model = json.load(f)
    jobs = {"fit.png": lambda p: fit(folder, p), "training_curve.png": lambda p: training_curve(model, p),
            "sensitivity.png": lambda p: sensitivity(summary, p), "delta_map.png": lambda p: delta_map(summary, p)}
    failed = False
    for name, job in jobs.items():
        try:
            job(os.path.join(folder, name))
        except Exception as e:  # one plot failing must not lose the others
            plt.close("all")
            print(f"plot_tuning: {name} not drawn: {type(e).__name__}: {e}", file=sys.stderr)
            failed = True
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
