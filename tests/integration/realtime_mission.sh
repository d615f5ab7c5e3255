#!/usr/bin/env bash
# Realtime mode end to end (issue 6, "realtime mode runs a short scenario at 1x ... the
# control-period jitter is reported"; issue 5, realtime delivery error; DESIGN.md "Modes"):
# 20 s of the paper scenario through `shoal run --mode realtime`. It must exit 0 having reached
# its last tick, truth.csv must cover the 20 s, the paced run (progress.json's wall time at the
# last tick) must take 20 s +- 3 s, and physics's realtime_jitter.json and the channel's
# comms_realtime.json must hold their figures, which are printed. The jitter and the delivery
# error are reported, not asserted (a loaded machine moves them), except a sanity bound of
# 50 ms on the delivery error's p99.
# Usage: realtime_mission.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
. "$src/tests/integration/mission_lib.sh"

run_mission realtime 120 "$src/deploy/scenarios/paper.yaml" --mode realtime --set run.duration_s=20
[ "$run_rc" -eq 0 ] || { show_log "$work/realtime.log"; fail "the realtime run exited $run_rc"; }

/usr/bin/python3 - "$run_dir" "$run_wall_s" <<'EOF'
import csv, json, os, sys
run, shoal_wall_s = sys.argv[1], float(sys.argv[2])
errors = []
def check(ok, message):
    if not ok:
        errors.append(message)

# The last tick: 20 s at the scenario's 20 ms tick, in progress.json and in truth.csv.
progress = json.load(open(f"{run}/progress.json"))
manifest = json.load(open(f"{run}/manifest.json"))
check(manifest.get("mode") == "realtime", f"manifest.json mode = {manifest.get('mode')!r}")
check(manifest.get("completed") is True, f"manifest.json completed = {manifest.get('completed')!r}")
check(progress["k"] == progress["last_k"] == 1000,
      f"progress.json k = {progress['k']}, last_k = {progress['last_k']}, expected 1000 (20 s at 20 ms)")
truth = list(csv.DictReader(open(f"{run}/truth.csv")))
ks = {int(r["k"]) for r in truth}
t_max = max(float(r["t"]) for r in truth)
check(ks == set(range(1001)), f"truth.csv has {len(ks)} ticks (max k {max(ks)}), expected 0..1000")
check(abs(t_max - 20.0) < 1e-9, f"truth.csv ends at t = {t_max} s, expected 20 s")
print(f"truth.csv: {len(truth)} rows, ticks 0..{max(ks)}, t up to {t_max} s")

# Paced at 1x: physics's wall time from its epoch to the last tick.
wall_s = progress["wall_s"]
print(f"wall time: paced run {wall_s:.2f} s (progress.json, real-time factor {progress['real_time_factor']:.3f}); "
      f"whole launch {manifest.get('wall_time_s', float('nan')):.2f} s (manifest.json); "
      f"shoal run with report {shoal_wall_s:.1f} s")
check(17.0 <= wall_s <= 23.0, f"the paced run took {wall_s:.2f} s of wall time, expected 20 s +- 3 s")

def figures(name):
    path = f"{run}/{name}"
    if not os.path.exists(path):
        errors.append(f"{name} is missing")
        return None
    j = json.load(open(path))
    for key in ("count", "mean_ms", "p50_ms", "p99_ms", "max_ms"):
        check(isinstance(j.get(key), (int, float)), f"{name}: no number {key}")
    print(f"{name}: {j.get('what')}: count {j.get('count')}, mean {j.get('mean_ms', 0):.3f} ms, "
          f"p50 {j.get('p50_ms', 0):.3f} ms, p99 {j.get('p99_ms', 0):.3f} ms, max {j.get('max_ms', 0):.3f} ms")
    extra = {k: v for k, v in j.items() if k not in ("what", "count", "mean_ms", "p50_ms", "p99_ms", "max_ms")}
    print(f"  {extra}")
    return j

jitter = figures("realtime_jitter.json")
if jitter:
    check(jitter["count"] == 1001, f"realtime_jitter.json counts {jitter['count']} ticks, expected 1001")
comms = figures("comms_realtime.json")
if comms:
    check(comms["count"] > 0, "comms_realtime.json: no delivery was published")
    check(comms["p99_ms"] < 50.0, f"delivery error p99 {comms['p99_ms']:.3f} ms, sanity bound 50 ms")

metrics_file = f"{run}/metrics.json"
if os.path.exists(metrics_file):
    metrics = json.load(open(metrics_file))
    print(f"metrics.json (reported, not asserted for 20 s): success {metrics.get('success')}, "
          f"real_time_factor {metrics.get('real_time_factor')}, reasons {metrics.get('failure_reasons')}")
    # The pacing is in the metrics and the report too (issue 17), the same figures as the files.
    rt = metrics.get("realtime") or {}
    if jitter:
        check((rt.get("tick_jitter_ms") or {}).get("p99_ms") == jitter["p99_ms"],
              f"metrics.json realtime.tick_jitter_ms {rt.get('tick_jitter_ms')} is not realtime_jitter.json's")
    if comms:
        check((rt.get("delivery_error_ms") or {}).get("p99_ms") == comms["p99_ms"],
              f"metrics.json realtime.delivery_error_ms {rt.get('delivery_error_ms')} is not comms_realtime.json's")
    report = open(f"{run}/report.md").read() if os.path.exists(f"{run}/report.md") else ""
    check("realtime: control-period jitter" in report, "report.md has no realtime jitter row")
else:
    check(False, "no metrics.json")

for e in errors:
    print("FAIL:", e, file=sys.stderr)
sys.exit(1 if errors else 0)
EOF
echo "ok: the realtime run reached its last tick at 1x and reported its jitter and delivery error"
