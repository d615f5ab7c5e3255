"""Draws the scaling bench's figures (tests/bench/swarm_scaling.sh, issue 33) from its scaling.json:
CPU per tick against N with the fitted N^a, the real-time factor, and the localisation error
beside the TDMA cycle. Nothing is measured here.
    /usr/bin/python3 -I tests/bench/plot_swarm_scaling.py SCALING_JSON OUT_PNG
"""
import json
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(scaling_json, out_png):
    data = json.loads(pathlib.Path(scaling_json).read_text())
    rows, fits = data["rows"], data["fits"]
    modes = list(dict.fromkeys(r["mode"] for r in rows))
    sizes = sorted({r["n"] for r in rows})
    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(13, 4))
    for mode, marker, color in zip(modes, "os", ("tab:blue", "tab:orange")):
        rs = [r for r in rows if r["mode"] == mode]
        ns = [r["n"] for r in rs]
        ax1.loglog(ns, [r["cpu_per_tick_us"] for r in rs], marker, color=color, label=mode)
        if mode in fits:
            f = fits[mode]
            ax1.loglog(ns, [f["c_us"] * x ** f["a"] for x in ns], "-", color=color, lw=0.8,
                       label=f"fit {f['c_us']:.0f} µs · N^{f['a']:.2f}")
        ax2.plot(ns, [r["rtf"] for r in rs], marker + "-", color=color, label=mode)
    # inprocess and lockstep give the same records, so the error is drawn once, from the first mode
    first = [r for r in rows if r["mode"] == modes[0]]
    ax3.plot([r["n"] for r in first], [r["loc_rms_m"] for r in first], "o-", color="tab:green", label="RMS")
    ax3.plot([r["n"] for r in first], [r["loc_max_m"] for r in first], "o:", color="tab:green", label="max")
    ax1.set_xlabel("vehicles N")
    ax1.set_ylabel("CPU per tick [µs], all processes")
    ax1.set_xticks(sizes)
    ax1.set_xticklabels([str(n) for n in sizes])
    ax1.legend(fontsize=8)
    ax2.axhline(1.0, color="grey", lw=0.8)
    ax2.set_xlabel("vehicles N")
    ax2.set_ylabel("real-time factor (simulated / wall)")
    ax2.set_ylim(bottom=0.0)
    ax2.legend(fontsize=8)
    ax3.set_ylim(bottom=0.0)
    ax3.set_xlabel("vehicles N")
    ax3.set_ylabel("localisation error [m], all vehicles")
    cycles = [next(r["cycle_s"] for r in rows if r["n"] == n) for n in sizes]
    twin = ax3.twinx()
    twin.plot(sizes, cycles, "k--", lw=0.8, label="TDMA cycle")
    twin.set_ylabel("TDMA cycle [s]")
    twin.set_ylim(bottom=0.0)
    ax3.legend(fontsize=8, loc="lower left")
    twin.legend(fontsize=8, loc="lower right")
    fig.suptitle(f"shoal swarm scaling: paper.yaml with N vehicles, object N − 1 m long, "
                 f"{data['simulated_s']:g} s runs")
    fig.tight_layout()
    fig.savefig(out_png, dpi=110)
    print(f"wrote {out_png}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
