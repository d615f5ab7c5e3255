#!/usr/bin/env bash
# Benchmark: how the cost grows with the swarm (issue 33). paper.yaml with N = 4, 6, 8, 12 and 16
# vehicles, each swarm built the way deploy/scenarios/swarm8.yaml builds eight: the object
# N − 1 m long (two vehicles a side 3 m apart at N = 4, neighbours (N − 1)/(N/2 − 1) m apart:
# always more than d_c = 2 m, so the collision potential between neighbours is silent at the
# start), `object.connection_points: auto`, and every vehicle trimmed 50/N N light so the swarm
# carries the object's 50 N wet weight. Each N runs SIMULATED_S simulated seconds in `inprocess`
# (one core, taskset -c 0) and in `lockstep` (every process over DDS, both cores), one after the
# other, and the script prints per N and mode: the real-time factor, the CPU time per tick and
# per tick per vehicle, the TDMA cycle (one slot per node, derived), the localisation error, the
# longest thrust saturation of any vehicle, the largest weld force, the formation's drift (RMS of
# each vehicle's p_obj from its start), the run's verdict, and the growth law CPU per tick ∝ N^a
# fitted by least squares in log-log.
# Asserts nothing about speed; fails only when a run does not finish.
#   tests/bench/swarm_scaling.sh BUILD_BIN [SIMULATED_S [OUT_DIR]]
# OUT_DIR (optional) receives scaling.json and scaling.png (plot_swarm_scaling.py; docs/performance.md).
# SHOAL_BENCH_SIZES="4 8" runs other sizes; SHOAL_BENCH_MODES="inprocess" one mode only.
set -euo pipefail
bin=$(cd "$1" && pwd)
simulated_s=${2:-60}
out_dir=${3:-}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(dirname "$(dirname "$here")")
scenario=$root/deploy/scenarios/paper.yaml
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$root/deploy/cyclonedds-loopback.xml}
read -r -a sizes <<<"${SHOAL_BENCH_SIZES:-4 6 8 12 16}"
read -r -a modes <<<"${SHOAL_BENCH_MODES:-inprocess lockstep}"
work=$(mktemp -d)
trap '[ -n "${SHOAL_BENCH_KEEP:-}" ] || rm -rf "$work"' EXIT

echo "swarm scaling bench: $scenario, N = ${sizes[*]}, run.duration_s=$simulated_s, $(nproc) cores," \
  "load average $(cut -d' ' -f1-3 /proc/loadavg)"

# swarm_sets N: the --set arguments of an N-vehicle swarm (the rule above).
swarm_sets() {
  local n=$1
  printf -- '--set\nobject.connection_points=auto\n--set\nvehicles.count=%s\n--set\nobject.size_m.0=%s\n' "$n" "$((n - 1))"
  printf -- '--set\nvehicles.hull.net_buoyancy_n=%s\n--set\nrun.duration_s=%s\n' "$(awk -v n="$n" 'BEGIN { print 50 / n }')" "$simulated_s"
}

# run_swarm N MODE: one run under $work/N-MODE, timed without its report (`times` before and
# after: the CPU time of `shoal` and every process it waited for, set-up and teardown included),
# then `shoal report` on it, untimed, for metrics.json.
run_swarm() {
  local n=$1 mode=$2 prefix=() sets status=0
  mapfile -t sets < <(swarm_sets "$n")
  [ "$mode" = inprocess ] && prefix=(taskset -c 0)
  "$bin/shoal" validate "$scenario" "${sets[@]}" >"$work/$n.scenario.yaml"
  mkdir -p "$work/$n-$mode"
  times >"$work/$n-$mode.times0"
  "${prefix[@]}" "$bin/shoal" run "$scenario" --mode "$mode" "${sets[@]}" --no-report \
    --runs-dir "$work/$n-$mode" >"$work/$n-$mode.out" 2>"$work/$n-$mode.err" || status=$?
  times >"$work/$n-$mode.times1"
  local run_dir
  run_dir=$(sed -n 's/^run: //p' "$work/$n-$mode.out")  # --no-report: stdout names the run folder
  if [ -z "$run_dir" ]; then
    echo "N = $n $mode: the run failed (exit $status):" >&2
    tail -n 20 "$work/$n-$mode.err" >&2
    exit 1
  fi
  "$bin/shoal" report "$run_dir" >"$work/$n-$mode.report" 2>&1 || true  # exit 1: not a success
  echo "$run_dir" >"$work/$n-$mode.dir"
  echo "N = $n $mode: exit $status, $run_dir" >&2
}

for n in "${sizes[@]}"; do
  for mode in "${modes[@]}"; do run_swarm "$n" "$mode"; done
done

/usr/bin/python3 -I - "$work" "$simulated_s" "$out_dir" "${#modes[@]}" "${modes[@]}" "${sizes[@]}" <<'EOF'
import json, math, pathlib, sys

work, simulated_s, out_dir = pathlib.Path(sys.argv[1]), float(sys.argv[2]), sys.argv[3]
mode_count = int(sys.argv[4])
modes, sizes = sys.argv[5:5 + mode_count], [int(n) for n in sys.argv[5 + mode_count:]]
import yaml

def children_cpu_s(times_file):  # the second line of bash's `times`: children's user and sys
    user, system = pathlib.Path(times_file).read_text().splitlines()[1].split()
    seconds = lambda text: float(text[:text.index("m")]) * 60 + float(text[text.index("m") + 1:-1])
    return seconds(user) + seconds(system)

def load(path):
    return json.loads(path.read_text()) if path.exists() else {}

rows = []
for n in sizes:
    resolved = yaml.safe_load((work / f"{n}.scenario.yaml").read_text())
    cycle_s = float(resolved["comms"]["schedule"]["cycle_s"])
    for mode in modes:
        run_dir = pathlib.Path((work / f"{n}-{mode}.dir").read_text().strip())
        manifest, progress, metrics = (load(run_dir / f) for f in ("manifest.json", "progress.json", "metrics.json"))
        ticks = progress["last_k"] + 1
        cpu_s = children_cpu_s(work / f"{n}-{mode}.times1") - children_cpu_s(work / f"{n}-{mode}.times0")
        loc = metrics.get("localisation", {})
        rows.append(dict(
            n=n, mode=mode, completed=bool(manifest.get("completed")), ticks=ticks,
            simulated_s=manifest["simulated_s"], wall_s=manifest["wall_time_s"],
            rtf=manifest["simulated_s"] / manifest["wall_time_s"], cpu_s=cpu_s,
            cpu_per_tick_us=cpu_s / ticks * 1e6, cpu_per_tick_vehicle_us=cpu_s / ticks / n * 1e6,
            cycle_s=cycle_s, loc_rms_m=loc.get("rms_m"), loc_max_m=loc.get("max_m"),
            contacts=metrics.get("contacts", {}).get("count"),
            saturated_s=max((metrics.get("thrust", {}).get("saturated_time_s") or {0: 0.0}).values()),
            weld_force_max_n=(metrics.get("welds") or {}).get("max_force_n"),
            formation_rms_m=(metrics.get("formation") or {}).get("rms_m"),
            failure_reasons=metrics.get("failure_reasons", []),
            run_dir=str(run_dir)))

fmt = lambda x, spec: "-" if x is None else format(x, spec)
print(f"{'N':>3} {'mode':9} {'done':4} {'RTF':>6} {'CPU/tick':>10} {'CPU/tick/veh':>12} "
      f"{'TDMA cycle':>10} {'loc RMS':>8} {'loc max':>8} {'contacts':>8} {'sat max':>7} {'weld F':>7} "
      f"{'form RMS':>8}  failure reasons (of a {simulated_s:g} s run)")
for r in rows:
    print(f"{r['n']:>3} {r['mode']:9} {'yes' if r['completed'] else 'NO':4} {r['rtf']:>5.1f}x "
          f"{r['cpu_per_tick_us']:>8.0f}us {r['cpu_per_tick_vehicle_us']:>10.0f}us {r['cycle_s']:>9.2f}s "
          f"{fmt(r['loc_rms_m'], '>7.3f')}m {fmt(r['loc_max_m'], '>7.3f')}m {fmt(r['contacts'], '>8')} "
          f"{r['saturated_s']:>6.1f}s {fmt(r['weld_force_max_n'], '>6.0f')}N {fmt(r['formation_rms_m'], '>7.3f')}m  "
          f"{'; '.join(r['failure_reasons']) or '-'}")

# CPU per tick = c · N^a: least squares on (ln N, ln CPU per tick), per mode.
fits = {}
for mode in modes:
    pts = [(math.log(r["n"]), math.log(r["cpu_per_tick_us"])) for r in rows if r["mode"] == mode]
    if len(pts) < 2:
        continue
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    a = sum((x - mx) * (y - my) for x, y in pts) / sum((x - mx) ** 2 for x, _ in pts)
    c = math.exp(my - a * mx)
    fits[mode] = dict(a=a, c_us=c)
    print(f"{mode}: CPU per tick = {c:.0f} us * N^{a:.2f} (least squares in log-log over N = {sizes})")

if out_dir:
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "scaling.json").write_text(json.dumps(dict(simulated_s=simulated_s, rows=rows, fits=fits), indent=1))
    print(f"wrote {out / 'scaling.json'}")
EOF
# The plot, from the figures just written (plot_swarm_scaling.py redraws it from them alone).
[ -z "$out_dir" ] || /usr/bin/python3 -I "$here/plot_swarm_scaling.py" "$out_dir/scaling.json" "$out_dir/scaling.png"
