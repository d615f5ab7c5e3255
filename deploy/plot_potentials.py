#!/usr/bin/python3 -I
"""Plot what a scenario's potential field does to one vehicle: the force of the swarm and
obstacle terms (eqs. 3 and 9) on a horizontal plane at the object's depth, computed point by
point by `shoal-vehicle eval-potentials`, so the picture is the agent's own arithmetic.

    deploy/plot_potentials.py SCENARIO [--set key=value ...] [--goal X,Y] [--out field.png] [--bin DIR]

G_d sits at --goal (default: on the track, abeam the first obstacle); peers are left out and
the arm is held inside its workspace, so the picture shows the terms that steer the swarm.
"""
import argparse
import json
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
BIN = ROOT / "build" / "bin"  # --bin: another build's (the sanitizer pass's, say)


def resolved_scenario(path, overrides):
    cmd = [str(BIN / "shoal"), "validate", str(path)]
    for o in overrides:
        cmd += ["--set", o]
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        sys.stderr.write(result.stderr)
        sys.exit(result.returncode)
    return yaml.safe_load(result.stdout)


def forces(params, states):
    """Every state's forces, by one `shoal-vehicle eval-potentials --lines` (one process for the
    grid: one per point took 57 s for 31 x 31)."""
    request = "".join(json.dumps({"params": params, "state": state}) + "\n" for state in states)
    result = subprocess.run([str(BIN / "shoal-vehicle"), "eval-potentials", "--lines"], input=request,
                            capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(result.stderr.strip())
    return [json.loads(line) for line in result.stdout.splitlines()]


def main():
    global BIN
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scenario")
    parser.add_argument("--set", action="append", default=[], dest="overrides")
    parser.add_argument("--goal", help="G_d as X,Y in W [m]")
    parser.add_argument("--grid", type=int, default=31, help="points per side")
    parser.add_argument("--out", default="potential_field.png")
    parser.add_argument("--bin", type=Path, help="where shoal and shoal-vehicle are (default: build/bin)")
    args = parser.parse_args()
    if args.bin is not None:
        BIN = args.bin.resolve()

    s = resolved_scenario(args.scenario, args.overrides)
    p = s["potentials"]
    ws_min = s["vehicles"]["ws_min_m"]
    params = {"R": p["R"], "ks": p["k_s"], "kp": p["k_p"], "dc": p["d_c"], "kc": p["k_c"],
              "ws_min": ws_min, "ws_max": p["ws_max"], "kws": p["k_ws"], "kra": p["k_ra"],
              "d_o": p["d_o"], "k_o": p["k_o"]}
    depth = s["object"]["initial_position_m"][2]
    obstacles = [(np.array(o["center_m"], float), o.get("diameter_m", 2 * o.get("radius_m", 0)) / 2)
                 for o in s.get("obstacles", [])]
    if args.goal:
        gx, gy = (float(v) for v in args.goal.split(","))
    elif obstacles:
        gx, gy = obstacles[0][0][0], 0.0
    else:
        gx, gy = s["track"]["waypoints_m"][0]
    goal = np.array([gx, gy, depth])

    span = max(p["R"], p["d_o"]) * 1.5
    xs = np.linspace(gx - span, gx + span, args.grid)
    ys = np.linspace(gy - span, gy + span, args.grid)
    fx = np.zeros((len(ys), len(xs)))
    fy = np.zeros_like(fx)
    arm = np.array([0.0, 0.0, (ws_min + p["ws_max"]) / 2])
    states, cells = [], []
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            self_p = np.array([x, y, depth])
            sensed = []
            for c, r in obstacles:
                d = self_p - c
                n = np.linalg.norm(d)
                if n > r:
                    sensed.append((c + d / n * r).tolist())  # nearest surface point
            states.append({"self": self_p.tolist(), "goal": goal.tolist(), "peers": [],
                           "arm_base": self_p.tolist(), "ee": (self_p + arm).tolist(), "obstacles": sensed})
            cells.append((j, i))
    for (j, i), answer in zip(cells, forces(params, states)):
        fx[j, i], fy[j, i] = answer["total"][0], answer["total"][1]

    magnitude = np.hypot(fx, fy)
    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    mesh = ax.pcolormesh(ys, xs, magnitude.T, shading="auto", cmap="viridis",
                         norm=matplotlib.colors.LogNorm(vmin=max(magnitude[magnitude > 0].min(), 1e-3)))
    fig.colorbar(mesh, ax=ax, label="|F| on the vehicle [N]")
    with np.errstate(invalid="ignore", divide="ignore"):
        ux, uy = fx / magnitude, fy / magnitude
    ax.quiver(ys, xs, uy.T, ux.T, color="white", scale=40, width=0.003)
    for c, r in obstacles:
        ax.add_patch(plt.Circle((c[1], c[0]), r, color="red", alpha=0.6))
        ax.add_patch(plt.Circle((c[1], c[0]), r + p["d_o"], color="red", fill=False, ls="--"))
    ax.add_patch(plt.Circle((gy, gx), p["R"], color="white", fill=False, ls=":"))
    ax.plot(gy, gx, "w*", ms=12)
    ax.set_xlabel("East y [m]")
    ax.set_ylabel("North x [m]")
    ax.set_aspect("equal")
    ax.set_title(f"{s.get('name', args.scenario)}: swarm + obstacle force (white: direction)\n"
                 f"G_d ★, R = {p['R']} m (dotted), obstacle + d_O = {p['d_o']} m (dashed)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(args.out)


if __name__ == "__main__":
    main()
