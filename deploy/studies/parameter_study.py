#!/usr/bin/python3 -I
"""One parameter at a time over Table 3 (issue 11, "What it must show").

For each control mode: eq. 24 (the scenario's potentials) over the baseline seeds, then each of
the ten parameters at the two ends of its Table 3 range with the other nine at eq. 24, each end
over the study seeds. Every run is `shoal run SCENARIO --mode inprocess --no-plots`; its CSV
records are deleted once its metrics.json is written (a run folder keeps scenario.yaml,
manifest.json, metrics.json and report.md). Writes into OUT:

  runs.csv       one row per run: mode, parameter, end, value, seed, l, l_signed, l_peak_m,
                 climb_m, safe, success, contacts, side, failure
  summary.json   per mode: the baseline's mean and standard deviation, per parameter the means
                 at both ends (over the runs without contact), Δl, and the issue's checks
  study.md       the table
  l_by_parameter.png   l against each parameter, both modes

Usage: deploy/studies/parameter_study.py --out DIR [--jobs 2] [--set key=value ...]
About 25 minutes on 2 cores for both modes at the defaults (130 runs of ~8 s each on one core).
"""
import argparse
import concurrent.futures
import csv
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)  # python3 -I leaves the script's folder out
import study_runs  # noqa: E402

# Table 3, in eq. 19's order: the scenario key and its four levels.
TABLE3 = [
    ("R", "potentials.R", [4, 4.5, 5, 5.5]),
    ("k_s", "potentials.k_s", [7, 8, 9, 10]),
    ("k_p", "potentials.k_p", [0.08, 0.1, 0.12, 0.14]),
    ("d_c", "potentials.d_c", [1, 1.5, 2, 2.5]),
    ("k_c", "potentials.k_c", [0.9, 1.2, 1.5, 1.8]),
    ("WS", "potentials.ws_max", [0.4, 0.6, 0.8, 1.0]),
    ("k_WS", "potentials.k_ws", [80, 100, 120, 140]),
    ("k_RA", "potentials.k_ra", [80, 100, 120, 140]),
    ("d_O", "potentials.d_o", [15, 16, 17, 18]),
    ("k_O", "potentials.k_o", [7, 8, 9, 10]),
]


def run_one(shoal, scenario, runs_dir, mode, sets, seed):
    """One inprocess run in `mode`; its metrics (or a failure description). Force mode has no
    transport controller (control.transport needs guidance)."""
    mode_sets = [f"control.mode={mode}"] + (["control.transport.enabled=false"] if mode == "force" else [])
    return study_runs.run_one(shoal, scenario, runs_dir, mode_sets + list(sets), seed)


def row_of(job, m):
    contacts = (m.get("contacts") or {}).get("count")
    first = (m.get("passages") or [{}])[0]
    return {"mode": job["mode"], "parameter": job["parameter"], "end": job["end"], "value": job["value"],
            "seed": job["seed"], "l": m.get("l"), "l_signed": m.get("l_signed"), "l_peak_m": m.get("l_peak_m"),
            "climb_m": m.get("climb_m"), "safe": m.get("safe"), "success": m.get("success"),
            "contacts": contacts, "side": first.get("side"),
            "failure": m.get("failure") or "; ".join(m.get("failure_reasons") or [])}


def mean(xs):
    return statistics.fmean(xs) if xs else None


def summarise(rows, modes):
    out = {}
    for mode in modes:
        base = [r for r in rows if r["mode"] == mode and r["parameter"] == "eq24" and r["l"] is not None]
        base_l = [r["l"] for r in base]
        base_clean = [r["l"] for r in base if not r["contacts"]]
        sd = statistics.stdev(base_clean) if len(base_clean) > 1 else None
        params = {}
        all_means = [mean(base_l)] if base_l else []
        sides = {r["side"] for r in rows if r["mode"] == mode and r["side"]}
        ends_collided = 0
        for name, _, _ in TABLE3:
            entry = {}
            for end in ("low", "high"):
                runs = [r for r in rows if r["mode"] == mode and r["parameter"] == name and r["end"] == end]
                clean = [r for r in runs if not r["contacts"] and r["l"] is not None]
                collided = len(runs) - len(clean)
                if collided:
                    ends_collided += 1
                entry[end] = {"value": runs[0]["value"] if runs else None, "l_mean": mean([r["l"] for r in clean]),
                              "l_mean_all": mean([r["l"] for r in runs if r["l"] is not None]),
                              "runs": len(runs), "with_contact": collided,
                              "climb_max_m": max((r["climb_m"] for r in clean if r["climb_m"] is not None), default=None)}
                if entry[end]["l_mean"] is not None:
                    all_means.append(entry[end]["l_mean"])
            lo, hi = entry["low"]["l_mean"], entry["high"]["l_mean"]
            entry["delta_l_m"] = None if lo is None or hi is None else hi - lo
            entry["moves"] = (entry["delta_l_m"] is not None and sd is not None and abs(entry["delta_l_m"]) >= 0.1
                              and abs(entry["delta_l_m"]) >= 3 * sd)
            params[name] = entry
        climbs = [r["climb_m"] for r in rows if r["mode"] == mode and not r["contacts"] and r["climb_m"] is not None]
        span = (max(all_means) - min(all_means)) if all_means else None
        movers = [n for n, e in params.items() if e["moves"]]
        out[mode] = {"l_sd_note": "sd over the baseline seeds without contact",
            "baseline": {"seeds": len(base_l), "l_mean": mean(base_clean), "l_sd": sd,
                         "l_mean_all": mean(base_l),
                         "l_sd_all": statistics.stdev(base_l) if len(base_l) > 1 else None,
                         "with_contact": sum(1 for r in base if r["contacts"])},
            "parameters": params,
            "checks": {"l_span_m": span, "movers": movers, "ends_with_contact": ends_collided,
                       "climb_max_m": max(climbs) if climbs else None, "sides": sorted(sides),
                       "span_ok": span is not None and span >= 0.5, "movers_ok": len(movers) >= 4,
                       "sd_ok": sd is not None and sd <= 0.05, "contacts_ok": ends_collided <= 4,
                       "climb_ok": bool(climbs) and max(climbs) <= 0.3, "one_side": len(sides) == 1},
        }
    return out


def fmt(x, digits=3):
    return "—" if x is None else f"{x:.{digits}f}"


def write_markdown(path, summary, args):
    lines = [f"# One parameter at a time: {os.path.basename(args.scenario)}", "",
             f"Command: `{' '.join(sys.argv)}`", ""]
    for mode, s in summary.items():
        b, c = s["baseline"], s["checks"]
        lines += [f"## control.mode: {mode}", "",
                  f"eq. 24 over {b['seeds']} seeds: l = {fmt(b['l_mean'])} m, sd {fmt(b['l_sd'])} m over the runs "
                  f"without contact ({b['with_contact']} with contact; over all: l = {fmt(b['l_mean_all'])} m, "
                  f"sd {fmt(b['l_sd_all'])} m).", "",
                  "| parameter | low | l [m] | high | l [m] | Δl [m] | runs with contact (or failed), low, high | moves (≥ 0.1 m and ≥ 3 sd) "
                  "| l low / high, all runs [m] |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for name, e in s["parameters"].items():
            lo, hi = e["low"], e["high"]
            lines.append(f"| {name} | {lo['value']} | {fmt(lo['l_mean'])} | {hi['value']} | {fmt(hi['l_mean'])} | "
                         f"{fmt(e['delta_l_m'])} | {lo['with_contact']}/{lo['runs']}, {hi['with_contact']}/{hi['runs']} | "
                         f"{'yes' if e['moves'] else 'no'} | {fmt(lo['l_mean_all'])} / {fmt(hi['l_mean_all'])} |")
        lines += ["", f"l spans {fmt(c['l_span_m'])} m; movers: {', '.join(c['movers']) or 'none'}; "
                      f"ends with a contact (or a failed run): {c['ends_with_contact']}; climb max {fmt(c['climb_max_m'])} m; "
                      f"sides: {', '.join(c['sides']) or '—'}.", ""]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def plot(path, rows, summary):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 5, figsize=(16, 6.5), sharey=True)
    colours = {"guidance": "tab:blue", "force": "tab:orange"}
    for ax, (name, _, levels) in zip(axes.flat, TABLE3):
        for mode, s in summary.items():
            e = s["parameters"][name]
            xs = [e["low"]["value"], e["high"]["value"]]
            ys = [e["low"]["l_mean"], e["high"]["l_mean"]]
            pts = [(x, y) for x, y in zip(xs, ys) if y is not None]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", color=colours.get(mode), label=mode)
            else:  # every run at both ends touched something: their means, dashed
                ys = [e["low"]["l_mean_all"], e["high"]["l_mean_all"]]
                pts = [(x, y) for x, y in zip(xs, ys) if y is not None]
                ax.plot([p[0] for p in pts], [p[1] for p in pts], "o--", color=colours.get(mode), mfc="none",
                        label=f"{mode} (runs with contact)")
            single = [(r["value"], r["l"]) for r in rows if r["mode"] == mode and r["parameter"] == name
                      and r["l"] is not None]
            ax.scatter([p[0] for p in single], [p[1] for p in single], s=8, alpha=0.4, color=colours.get(mode),
                       marker="x" if any(r["contacts"] for r in rows if r["parameter"] == name) else ".")
            b = s["baseline"]["l_mean"]
            if b is not None:
                ax.axhline(b, color=colours.get(mode), lw=0.6, ls=":")
        ax.set_title(name)
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("l [m]")
    axes[1][0].set_ylabel("l [m]")
    axes[0][0].legend(fontsize=8)
    fig.suptitle("l against each Table 3 parameter (ends: mean over seeds without contact; dotted: eq. 24)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def read_rows(path):
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            for k in ("l", "l_signed", "l_peak_m", "climb_m"):
                r[k] = float(r[k]) if r[k] not in ("", "None") else None
            r["contacts"] = int(r["contacts"]) if r["contacts"] not in ("", "None") else None
            r["side"] = r["side"] or None
            rows.append(r)
    return rows


def write_outputs(args, rows, modes, extra):
    summary = summarise(rows, modes)
    summary.update(extra)
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    write_markdown(os.path.join(args.out, "study.md"), {m: summary[m] for m in modes}, args)
    plot(os.path.join(args.out, "l_by_parameter.png"), rows, {m: summary[m] for m in modes})
    print(os.path.join(args.out, "study.md"))
    return 0


def summarise_folder(args):
    rows = read_rows(os.path.join(args.out, "runs.csv"))
    modes = [m for m in args.modes if any(r["mode"] == m for r in rows)]
    return write_outputs(args, rows, modes, {"command": " ".join(sys.argv)})


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="study folder (created)")
    ap.add_argument("--scenario", default=os.path.join(ROOT, "deploy", "scenarios", "paper.yaml"))
    ap.add_argument("--shoal", default=os.path.join(ROOT, "build", "bin", "shoal"))
    ap.add_argument("--modes", nargs="+", default=["guidance", "force"], choices=["guidance", "force"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3], help="seeds of each end")
    ap.add_argument("--baseline-seeds", nargs="+", type=int, default=[1, 2, 3, 4, 5])
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--set", dest="sets", action="append", default=[], help="extra override for every run")
    ap.add_argument("--summarise-only", action="store_true", help="rebuild summary, table and plot from OUT/runs.csv")
    args = ap.parse_args()
    if args.summarise_only:
        return summarise_folder(args)
    if not os.access(args.shoal, os.X_OK):
        print(f"parameter_study: no launcher at {args.shoal} (build first: deploy/shoal setup)", file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    runs_dir = os.path.join(args.out, "runs")

    jobs = []
    for mode in args.modes:
        for seed in args.baseline_seeds:
            jobs.append({"mode": mode, "parameter": "eq24", "end": "", "value": "", "seed": seed, "sets": []})
        for name, key, levels in TABLE3:
            for end, value in (("low", levels[0]), ("high", levels[-1])):
                for seed in args.seeds:
                    jobs.append({"mode": mode, "parameter": name, "end": end, "value": value, "seed": seed,
                                 "sets": [f"{key}={value}"]})
    rows = []
    started = time.monotonic()
    with open(os.path.join(args.out, "runs.csv"), "w", newline="") as f, \
            concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        writer = None
        futures = {pool.submit(run_one, args.shoal, args.scenario, runs_dir, j["mode"], args.sets + j["sets"],
                               j["seed"]): j for j in jobs}
        for n, fut in enumerate(concurrent.futures.as_completed(futures), 1):
            row = row_of(futures[fut], fut.result())
            rows.append(row)
            if writer is None:
                writer = csv.DictWriter(f, fieldnames=list(row))
                writer.writeheader()
            writer.writerow(row)
            f.flush()
            elapsed = time.monotonic() - started
            eta = elapsed / n * (len(jobs) - n)
            print(f"\r[{n}/{len(jobs)}] {elapsed:.0f} s, ETA {eta:.0f} s: {row['mode']} {row['parameter']} "
                  f"{row['end']} seed {row['seed']}: l = {fmt(row['l'])} m{' CONTACT' if row['contacts'] else ''}   ",
                  end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    return write_outputs(args, rows, args.modes, {"command": " ".join(sys.argv), "wall_s": time.monotonic() - started})


if __name__ == "__main__":
    sys.exit(main())
