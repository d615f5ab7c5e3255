#!/usr/bin/python3
"""Report of a lockstep-probe run (the demo until the mission is built): report.md with the
barrier round-trip figures and a plot, from the run folder's records.

    deploy/report_probe.py RUN_DIR
"""
import csv
import statistics
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def percentile(sorted_values, q):
    return sorted_values[min(len(sorted_values) - 1, int(q * len(sorted_values)))]


def main(run_dir: Path) -> int:
    leader = run_dir / "leader.csv"
    timing = run_dir / "barrier_roundtrip_ns.txt"
    if not leader.exists() or not timing.exists():
        print(f"report_probe: {run_dir} has no leader.csv or barrier_roundtrip_ns.txt", file=sys.stderr)
        return 2
    with leader.open() as f:
        rows = list(csv.DictReader(f))
    ticks = len({r["k"] for r in rows})
    live = sorted({int(r["live"]) for r in rows})
    round_trips_us = [int(line) / 1000 for line in timing.read_text().split()]
    steady = sorted(round_trips_us[100:] or round_trips_us)

    fig, (ax_t, ax_h) = plt.subplots(1, 2, figsize=(11, 4))
    ax_t.plot(range(len(round_trips_us)), round_trips_us, lw=0.5)
    ax_t.set_xlabel("tick k")
    ax_t.set_ylabel("barrier round trip [µs]")
    ax_t.set_title("leader Tick → every live follower answered")
    ax_t.set_yscale("log")
    ax_h.hist(steady, bins=60, range=(0, percentile(steady, 0.995)))  # the tail is in the left plot
    ax_h.set_xlabel("barrier round trip [µs]")
    ax_h.set_ylabel("ticks")
    ax_h.set_title(f"after warm-up: p50 {percentile(steady, 0.5):.0f} µs, p99 {percentile(steady, 0.99):.0f} µs")
    fig.tight_layout()
    fig.savefig(run_dir / "barrier_roundtrip.png", dpi=110)

    report = f"""# Lockstep probe run

The mission (physics server, vehicle and ROSV agents, comms emulator) is not built yet, so the
demo runs the lockstep probe: one leader (the physics role) and followers (the agent role)
running the real protocol of DESIGN.md over DDS on loopback.

| figure | value |
|---|---|
| ticks | {ticks} |
| live set sizes seen | {", ".join(map(str, live))} |
| samples recorded by the leader | {len(rows)} |
| barrier round trip p50 (after 100 warm-up ticks) | {percentile(steady, 0.5):.1f} µs |
| barrier round trip p99 | {percentile(steady, 0.99):.1f} µs |
| barrier round trip mean | {statistics.fmean(steady):.1f} µs |

![barrier round trip](barrier_roundtrip.png)
"""
    (run_dir / "report.md").write_text(report)
    print(run_dir / "report.md")
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    sys.exit(main(Path(sys.argv[1])))
