"""The report's plots (matplotlib, Agg, PNG at 150 dpi), each written atomically.

trajectories.png       XY paths (East right, North up) with the obstacles and object snapshots
lateral_error.png      the object's cross-track error against time (the paper's Figure 8)
localisation_error.png |p_est − p_true| per vehicle against time
comms_timeline.png     one row per link, a marker per frame at t_tx coloured by its fate
"""
import os
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from geometry import apply  # noqa: E402
from records import new_file_mode  # noqa: E402

DPI = 150
FATE_COLOURS = {
    "delivered": "tab:green", "out_of_range": "tab:purple", "random_loss": "tab:red",
    "collision": "tab:orange", "half_duplex": "tab:brown", "queue_overflow": "tab:pink",
    "fault": "black",
}
# object snapshots (before, at, after): colours apart from the vehicles' tab:blue … tab:red
SNAPSHOT_STYLES = (("tab:purple", "--"), ("black", "-"), ("tab:olive", "-."))
PLOTS = ("trajectories.png", "lateral_error.png", "localisation_error.png", "comms_timeline.png")


def save(fig, path):
    """savefig to a temporary file in the same folder, then rename over `path`."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", dir=folder)
    try:
        os.fchmod(fd, new_file_mode())
        with os.fdopen(fd, "wb") as f:
            fig.savefig(f, format="png", dpi=DPI)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    finally:
        plt.close(fig)


def no_data(ax, text):
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="grey")


def footprint(centre, R, size):
    """The box's mid-plane rectangle projected on the horizontal, as (east, north) points."""
    hx, hy = size[0] / 2.0, size[1] / 2.0
    out = []
    for u in ((hx, hy, 0.0), (hx, -hy, 0.0), (-hx, -hy, 0.0), (-hx, hy, 0.0)):
        p = apply(R, u)
        out.append((centre[1] + p[1], centre[0] + p[0]))
    return out


def _draw_world(ax, s, with_snapshots):
    track = s["track"]
    if track.waypoints:
        ax.plot([w[1] for w in track.waypoints], [w[0] for w in track.waypoints], "--",
                color="0.6", lw=1, label="desired track")
    for o in s["obstacles"]:
        ax.add_patch(Circle((o["center_m"][1], o["center_m"][0]), o["diameter_m"] / 2.0,
                            facecolor="tab:red", alpha=0.35, edgecolor="tab:red",
                            label="obstacle" if o["index"] == s["obstacles"][0]["index"] else None))
    if s["rosv"] is not None:
        ax.plot([p[1] for p in s["rosv"].p], [p[0] for p in s["rosv"].p], ":", color="0.4",
                lw=1, label="ROSV")
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, (name, v) in enumerate(s["vehicles"].items()):
        ax.plot([p[1] for p in v.p], [p[0] for p in v.p], lw=0.9, color=colours[i % len(colours)],
                label=name)
    obj = s["object"]
    if obj is not None:
        ax.plot([p[1] for p in obj.p], [p[0] for p in obj.p], color="black", lw=1.8,
                label="object")
        if with_snapshots:
            for n, (label, i) in enumerate(s["snapshots"]):
                colour, ls = SNAPSHOT_STYLES[n % len(SNAPSHOT_STYLES)]
                poly = footprint(obj.p[i], obj.R[i], s["object_size"])
                ax.add_patch(Polygon(poly, closed=True, fill=False, lw=1.6, ls=ls,
                                     edgecolor=colour,
                                     label=f"object {label} (t = {obj.t[i]:.0f} s)"))
                for name, v in s["vehicles"].items():
                    j = v.at_k.get(obj.k[i])
                    if j is not None:
                        ax.plot(v.p[j][1], v.p[j][0], "s", ms=3.5, color=colour)


def trajectories(s, path, title):
    fig, (ax_all, ax_zoom) = plt.subplots(1, 2, figsize=(12, 6.5))
    if s["object"] is None and not s["vehicles"]:
        for ax in (ax_all, ax_zoom):
            no_data(ax, "no trajectory (truth.csv missing or empty)")
    _draw_world(ax_all, s, with_snapshots=False)
    _draw_world(ax_zoom, s, with_snapshots=True)
    for ax in (ax_all, ax_zoom):
        ax.set_xlabel("East [m]")
        ax.set_ylabel("North [m]")
        ax.grid(True, lw=0.3)
    ax_all.set_aspect("equal", adjustable="datalim")
    ax_all.autoscale_view()
    ax_all.set_title("whole run")
    # The zoom: a square around the first obstacle holding the three snapshots.
    obj = s["object"]
    if s["obstacles"] and obj is not None:
        o = s["obstacles"][0]
        half = s["object_size"][0] + o["diameter_m"] + 0.5 * max(s["object_size"][:2]) + 2.0
        pts = [obj.p[i] for _, i in s["snapshots"]]
        half = max([half] + [abs(p[0] - o["center_m"][0]) + 3.0 for p in pts]
                   + [abs(p[1] - o["center_m"][1]) + 3.0 for p in pts])
        ax_zoom.set_xlim(o["center_m"][1] - half, o["center_m"][1] + half)
        ax_zoom.set_ylim(o["center_m"][0] - half, o["center_m"][0] + half)
        ax_zoom.set_aspect("equal", adjustable="box")
        ax_zoom.set_title("near the obstacle: object before, at and after passing")
    else:
        ax_zoom.set_aspect("equal", adjustable="datalim")
        ax_zoom.autoscale_view()
        ax_zoom.set_title("object at start, middle and end")
    handles, labels = ax_zoom.get_legend_handles_labels()
    if handles:
        ax_zoom.legend(fontsize=7, loc="best")
    fig.suptitle(f"{title}: trajectories in W (NED, seen from above)")
    fig.tight_layout()
    save(fig, path)


def lateral_error(s, metrics, path, title):
    fig, ax = plt.subplots(figsize=(10, 4.5))
    t, e = s["lateral"]
    if t:
        ax.plot(t, e, color="black", lw=1.2, label="object cross-track error")
        thr = s["threshold_m"]
        ax.axhspan(-thr, thr, color="tab:green", alpha=0.15, label=f"|e| < {thr:g} m")
        for p in s["passages"]:
            if p["reached"]:
                ax.axvline(p["t_s"], color="tab:red", lw=1, ls="--",
                           label=f"passing obstacle {p['obstacle']} (t = {p['t_s']:.1f} s)")
                ax.plot([p["t_s"]], [p["object_lateral_m"]], "o", color="tab:red", ms=4)
        tr = metrics["tracking"]
        if tr.get("passed_t_s") is not None:
            ax.axvspan(tr["passed_t_s"], tr["passed_t_s"] + s["within_s"], color="tab:blue",
                       alpha=0.07, label=f"{s['within_s']:g} s to get back on track")
        if tr.get("back_on_track_t_s") is not None:
            ax.axvline(tr["back_on_track_t_s"], color="tab:green", lw=1, ls=":",
                       label=f"back on track (t = {tr['back_on_track_t_s']:.1f} s)")
        ax.legend(fontsize=8, loc="best")
    else:
        no_data(ax, "no object trajectory (truth.csv missing or empty)")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("lateral error e [m] (+ starboard)")
    ax.set_title(f"{title}: the object's lateral tracking error")
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    save(fig, path)


def localisation_error(s, path, title):
    fig, ax = plt.subplots(figsize=(10, 4.5))
    series = s.get("localisation") or {}
    for name, (t, err) in series.items():
        ax.plot(t, err, lw=0.9, label=name)
    if series:
        ax.legend(fontsize=8, loc="best")
        peak = max(max(err) for _, err in series.values())
        ax.set_ylim(0.0, peak * 1.05 if peak > 0 else 1.0)
    else:
        no_data(ax, "no localisation error (estimates.csv or truth.csv missing or empty)")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("|p_est − p_true| [m]")
    ax.set_title(f"{title}: each vehicle's own position estimate against the truth")
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    save(fig, path)


def comms_timeline(s, path, title, node_key):
    links = sorted(s.get("comms") or {}, key=lambda l: (node_key(l[0]), node_key(l[1])))
    fig, ax = plt.subplots(figsize=(11, max(3.0, 0.28 * len(links) + 1.5)))
    if links:
        fates = {}
        for row, link in enumerate(links):
            for t_tx, fate in s["comms"][link]:
                fates.setdefault(fate, ([], []))
                fates[fate][0].append(t_tx)
                fates[fate][1].append(row)
        order = [f for f in FATE_COLOURS if f in fates] + sorted(f for f in fates
                                                                 if f not in FATE_COLOURS)
        for fate in order:
            xs, ys = fates[fate]
            ax.scatter(xs, ys, marker="|", s=40, linewidths=1.0,
                       color=FATE_COLOURS.get(fate, "tab:gray"), label=f"{fate} ({len(xs)})")
        ax.set_yticks(range(len(links)))
        ax.set_yticklabels([f"{a}→{b}" for a, b in links], fontsize=7)
        ax.set_ylim(-0.7, len(links) - 0.3)
        ax.invert_yaxis()
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    else:
        no_data(ax, "no comms records (comms.csv missing or empty)")
    ax.set_xlabel("time of transmission t_tx [s]")
    ax.set_ylabel("link (src→dst)")
    ax.set_title(f"{title}: acoustic frames by fate")
    ax.grid(True, axis="x", lw=0.3)
    fig.tight_layout()
    save(fig, path)


def draw_all(series, metrics, run_dir, title, node_key):
    """Writes every plot into run_dir; returns {file: None or the error it hit}."""
    jobs = {
        "trajectories.png": lambda p: trajectories(series, p, title),
        "lateral_error.png": lambda p: lateral_error(series, metrics, p, title),
        "localisation_error.png": lambda p: localisation_error(series, p, title),
        "comms_timeline.png": lambda p: comms_timeline(series, p, title, node_key),
    }
    out = {}
    for name, job in jobs.items():
        try:
            job(os.path.join(run_dir, name))
            out[name] = None
        except Exception as e:  # one plot failing must not lose the others or the report
            plt.close("all")
            out[name] = f"{type(e).__name__}: {e}"
    return out
