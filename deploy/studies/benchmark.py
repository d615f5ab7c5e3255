#!/usr/bin/python3 -I
"""The benchmark scenes of issue 28: the transport job outside the arranged scene.

Each scene is a copy of deploy/scenarios/paper.yaml in deploy/scenarios/benchmark/ that differs
from it only in its `# differs: KEY=VALUE` lines (integration.mission_scenarios checks them);
`--write-scenes` writes them anew from paper.yaml (run it after changing paper.yaml). The study runs
every scene over the seeds (default 1-3), each run `shoal run SCENE --mode inprocess --no-plots`,
keeping only the object's track of each run, and writes into OUT:

  runs.csv         one row per run: scene, seed, success, contacts, the clearances (object, vehicle
                   and arm links to the obstacles, arms to the object), back on the track, the
                   largest lateral error after it, l, climb, the cruise internal force
  benchmark.md     the table (per scene: the worst over its seeds), with the issue's checks
  benchmark.png    small multiples: the object's track in every scene, seed 1, obstacles drawn

Usage: deploy/studies/benchmark.py --out DIR [--jobs 2] [--seeds 1 2 3] [--scenes NAME ...]
       deploy/studies/benchmark.py --write-scenes
       deploy/studies/benchmark.py --out DIR --summarise-only
About 12 minutes on 2 cores for the 25 scenes x 3 seeds (one run ~15 s on one core).
"""
import argparse
import concurrent.futures
import copy
import csv
import math
import os
import shutil
import sys
import time

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)  # python3 -I leaves the script's folder out
import study_runs  # noqa: E402

SCENARIOS = os.path.join(ROOT, "deploy", "scenarios")
SCENE_DIR = os.path.join(SCENARIOS, "benchmark")


def _current(speed, heading):
    """A current of `speed` m/s coming from `heading` relative to the (northbound) track:
    port = from the west, flowing east (+y in NED)."""
    flow = {"port": (0.0, 1.0), "starboard": (0.0, -1.0), "ahead": (-1.0, 0.0), "astern": (1.0, 0.0),
            "port_bow": (-math.sqrt(0.5), math.sqrt(0.5)), "starboard_bow": (-math.sqrt(0.5), -math.sqrt(0.5))}[heading]
    x, y = (round(speed * f, 4) + 0.0 for f in flow)
    return [("ocean.current_mps", f"[{x:g}, {y:g}, 0]")]


def scenes():
    """(name, what it tests, [(dotted key, value)]) for every scene, paper.yaml's values otherwise."""
    out = []
    for y in (-1.5, -1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0, 1.5):
        out.append((f"obstacle_y{y:g}", f"the obstacle {y:g} m off the track (+: starboard), at the object's depth",
                    [("obstacles.0.center_m.1", y)]))
    for speed in (0.1, 0.2):
        for heading in ("port", "starboard", "ahead", "astern", "port_bow", "starboard_bow"):
            out.append((f"current_{speed:g}_{heading}", f"a {speed:g} m/s current from {heading.replace('_', ' ')}",
                        _current(speed, heading)))
    out.append(("two_obstacles", "one obstacle on the track, a second 15 m later 1 m off to port (the other side "
                "from the first one's starboard pass)",
                [("obstacles", "[{center_m: [40, 0, 11], diameter_m: 2}, {center_m: [55, -1, 11], diameter_m: 2}]")]))
    out.append(("turn", "a 90-degree turn to starboard at 25 m, the obstacle on the new leg 20 m after it",
                [("track.waypoints_m", "[[0, 0], [25, 0], [25, 60]]"),
                 ("obstacles", "[{center_m: [25, 20, 11], diameter_m: 2}]")]))
    out.append(("sonar_130", "a forward-looking sonar in place of the ideal ring: 130 x 20-degree beams, 30 m "
                "range, the object and the other hulls in its way",
                [("sensors.obstacle.fov_deg", 130), ("sensors.obstacle.range_m", 30),
                 ("sensors.obstacle.vertical_fov_deg", 20), ("sensors.obstacle.occlusion", True)]))
    return out


def _set(node, dotted, value):
    parts = dotted.split(".")
    for p in parts[:-1]:
        node = node[int(p)] if isinstance(node, list) else node.setdefault(p, {})
    last = parts[-1]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value


def write_scenes():
    with open(os.path.join(SCENARIOS, "paper.yaml")) as f:
        paper = yaml.safe_load(f)
    os.makedirs(SCENE_DIR, exist_ok=True)
    for old in os.listdir(SCENE_DIR):
        if old.endswith(".yaml"):
            os.remove(os.path.join(SCENE_DIR, old))
    for name, what, sets in scenes():
        scene = copy.deepcopy(paper)
        scene["name"] = name
        for key, value in sets:
            _set(scene, key, yaml.safe_load(value) if isinstance(value, str) else value)
        header = [f"# Benchmark scene (issue 28): {what}.",
                  "# Written by deploy/studies/benchmark.py --write-scenes from deploy/scenarios/paper.yaml: edit",
                  "# the script, not this file. It differs from paper.yaml only in the `differs:` lines below",
                  "# (integration.mission_scenarios checks them).",
                  *[f"# differs: {key}={str(value).lower() if isinstance(value, bool) else value}"
                    for key, value in sets]]
        body = yaml.safe_dump(scene, sort_keys=False, default_flow_style=None, width=100)
        with open(os.path.join(SCENE_DIR, f"{name}.yaml"), "w") as f:
            f.write("\n".join(header) + "\n" + body)
    print(f"wrote {len(scenes())} scenes into {os.path.relpath(SCENE_DIR, ROOT)}/")


# ---- the study ---------------------------------------------------------------------------------

FIELDS = ["scene", "seed", "success", "contacts", "first_contact", "object_obstacle_m", "vehicle_obstacle_m",
          "arm_obstacle_m", "arm_object_m", "back_on_track", "max_lateral_after_back_m", "after_back_s", "l",
          "l_signed", "climb_m", "internal_cross_mean_n", "internal_cross_max_n", "failure"]


def row_of(scene, seed, m):
    if "failure" in m:
        return {"scene": scene, "seed": seed, "failure": m["failure"]}
    c = m.get("clearance") or {}
    t = m.get("tracking") or {}
    pairs = (m.get("contacts") or {}).get("pairs") or []
    ifc = ((m.get("internal_force_n") or {}).get("cross_track") or {})
    return {"scene": scene, "seed": seed, "success": m.get("success"), "contacts": (m.get("contacts") or {}).get("count"),
            "first_contact": f"{'–'.join(pairs[0]['bodies'])}@{pairs[0]['first_t']:.1f}" if pairs else "",
            "object_obstacle_m": c.get("object_obstacle_m"), "vehicle_obstacle_m": c.get("vehicle_obstacle_m"),
            "arm_obstacle_m": c.get("arm_obstacle_m"), "arm_object_m": c.get("arm_object_m"),
            "back_on_track": t.get("back_on_track"), "max_lateral_after_back_m": t.get("max_lateral_after_back_m"),
            "after_back_s": t.get("records_after_back_s"), "l": m.get("l"), "l_signed": m.get("l_signed"), "climb_m": m.get("climb_m"),
            "internal_cross_mean_n": ifc.get("mean"), "internal_cross_max_n": ifc.get("max"),
            "failure": "; ".join(m.get("failure_reasons") or [])}


def _num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def passes(r):
    """The issue's check of a benchmark run: no contact of any kind, object and arm clearance to the
    obstacles >= 0.3 m, back on the track."""
    return (str(r.get("contacts")) == "0" and (_num(r.get("object_obstacle_m")) or -1) >= 0.3
            and (_num(r.get("arm_obstacle_m")) or -1) >= 0.3 and str(r.get("back_on_track")) == "True")


def fmt(x, digits=2):
    x = _num(x)
    return "—" if x is None else f"{x:.{digits}f}"


def write_markdown(path, rows):
    by_scene = {}
    for r in rows:
        by_scene.setdefault(r["scene"], []).append(r)
    lines = ["| scene | seeds passing | contacts (worst) | object / arm clearance to obstacles, min [m] | "
             "arm–object min [m] | back on track | max lateral after back [m] | l [m] (seed 1) | first failure |",
             "|---|---|---|---|---|---|---|---|---|"]
    total = passing = 0
    for name, _, _ in scenes():
        rs = sorted(by_scene.get(name, []), key=lambda r: int(r["seed"]))
        if not rs:
            continue
        ok = [passes(r) for r in rs]
        total += len(rs)
        passing += sum(ok)
        worst = lambda key: min((_num(r.get(key)) for r in rs if _num(r.get(key)) is not None), default=None)
        most = lambda key: max((_num(r.get(key)) for r in rs if _num(r.get(key)) is not None), default=None)
        bad = next((r for r, k in zip(rs, ok) if not k), None)
        why = ""
        if bad is not None:
            why = f"seed {bad['seed']}: " + (bad.get("failure") or bad.get("first_contact") or
                                             f"back on track {bad.get('back_on_track')}")
        lines.append(f"| {name} | {sum(ok)}/{len(rs)} | {int(most('contacts') or 0)} | {fmt(worst('object_obstacle_m'))} / "
                     f"{fmt(worst('arm_obstacle_m'))} | {fmt(worst('arm_object_m'), 3)} | "
                     f"{sum(str(r.get('back_on_track')) == 'True' for r in rs)}/{len(rs)} | "
                     f"{fmt(most('max_lateral_after_back_m'))} | {fmt(rs[0].get('l_signed'))} | {why[:90]} |")
    lines.append("")
    lines.append(f"{passing} of {total} runs pass (no contact of any kind, object and arm clearance to the obstacles "
                 f">= 0.3 m, back on the track); l is signed, + to starboard.")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return passing, total


def plot(path, tracks, scenes_run):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n = len(scenes_run)
    cols = 5
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False)
    for ax in axes.flat:
        ax.set_visible(False)
    for ax, name in zip(axes.flat, scenes_run):
        ax.set_visible(True)
        scene = yaml.safe_load(open(os.path.join(SCENE_DIR, f"{name}.yaml")))
        wp = scene["track"]["waypoints_m"]
        ax.plot([p[1] for p in wp], [p[0] for p in wp], color="0.6", lw=0.8, ls="--")
        for o in scene.get("obstacles") or []:
            ax.add_patch(plt.Circle((o["center_m"][1], o["center_m"][0]), o["diameter_m"] / 2, color="tab:red", alpha=0.5))
        for seed, (xs, ys) in sorted(tracks.get(name, {}).items()):
            ax.plot(ys, xs, lw=0.9, label=f"seed {seed}")
        ax.set_title(name, fontsize=8)
        # East across, stretched: the side steps are metres on a track of tens of metres.
        east = [p[1] for p in wp] + [y for _, ys in tracks.get(name, {}).values() for y in ys]
        ax.set_xlim(min(east) - 3.0, max(east) + 3.0)
        ax.tick_params(labelsize=6)
    fig.suptitle("The object's centre in every benchmark scene, every seed (east across, stretched; north up; "
                 "track dashed; obstacles red)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def object_track(run_dir, every=50):
    xs, ys = [], []
    with open(os.path.join(run_dir, "truth.csv")) as f:
        for i, r in enumerate(csv.DictReader(f)):
            if r["body"] == "object" and int(r["k"]) % every == 0:
                xs.append(float(r["x"]))
                ys.append(float(r["y"]))
    return xs, ys


def run_study(args):
    names = args.scenes or [name for name, _, _ in scenes()]
    jobs = [(name, seed) for name in names for seed in args.seeds]
    runs_dir = os.path.join(args.out, "runs")
    os.makedirs(runs_dir, exist_ok=True)
    rows, tracks = [], {}
    started = time.time()
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(study_runs.run_one, args.shoal, os.path.join(SCENE_DIR, f"{name}.yaml"), runs_dir,
                               args.sets, seed, keep=("truth.csv",)): (name, seed) for name, seed in jobs}
        for done, future in enumerate(concurrent.futures.as_completed(futures), 1):
            name, seed = futures[future]
            m = future.result()
            row = row_of(name, seed, m)
            rows.append(row)
            if "run_dir" in m:
                tracks.setdefault(name, {})[seed] = object_track(m["run_dir"])
                os.remove(os.path.join(m["run_dir"], "truth.csv"))
            elapsed = time.time() - started
            print(f"[{done}/{len(jobs)}] {name} seed {seed}: {'pass' if passes(row) else 'FAIL'} "
                  f"(elapsed {elapsed:.0f} s, about {elapsed / done * (len(jobs) - done):.0f} s left)", file=sys.stderr)
    rows.sort(key=lambda r: (names.index(r["scene"]), int(r["seed"])))
    with open(os.path.join(args.out, "runs.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k) for k in FIELDS})
    with open(os.path.join(args.out, "tracks.yaml"), "w") as f:
        yaml.safe_dump({n: {s: [list(map(float, xy[0])), list(map(float, xy[1]))] for s, xy in t.items()}
                        for n, t in tracks.items()}, f)
    return rows, tracks, names


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="output folder")
    ap.add_argument("--shoal", default=os.path.join(ROOT, "build", "bin", "shoal"))
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--scenes", nargs="+", help="only these scenes")
    ap.add_argument("--set", dest="sets", action="append", default=[], help="key=value for every run")
    ap.add_argument("--write-scenes", action="store_true", help="write deploy/scenarios/benchmark/ from paper.yaml")
    ap.add_argument("--summarise-only", action="store_true", help="table and figure from OUT's runs.csv")
    args = ap.parse_args()
    if args.write_scenes:
        write_scenes()
        return 0
    if not args.out:
        ap.error("--out is required")
    unknown = set(args.scenes or []) - {name for name, _, _ in scenes()}
    if unknown:
        ap.error(f"no such scene: {', '.join(sorted(unknown))}")
    if args.summarise_only:
        with open(os.path.join(args.out, "runs.csv")) as f:
            rows = list(csv.DictReader(f))
        with open(os.path.join(args.out, "tracks.yaml")) as f:
            tracks = yaml.safe_load(f) or {}
        names = [n for n, _, _ in scenes() if any(r["scene"] == n for r in rows)]
    else:
        if not os.path.exists(args.shoal):
            ap.error(f"{args.shoal} not found: build first (deploy/shoal setup)")
        rows, tracks, names = run_study(args)
    passing, total = write_markdown(os.path.join(args.out, "benchmark.md"), rows)
    plot(os.path.join(args.out, "benchmark.png"), {n: {int(s): v for s, v in t.items()} for n, t in tracks.items()},
         names)
    print(open(os.path.join(args.out, "benchmark.md")).read())
    return 0 if passing == total else 1


if __name__ == "__main__":
    sys.exit(main())
