#!/usr/bin/env bash
# Benchmark: what a slow link to one host costs (docs/performance.md). The paper scenario across
# network namespaces (one per vehicle, tests/integration/netns_lib.sh), v2's link through
# tests/support/tap_delay.py, once per one-way delay in DELAYS_MS (the relay's delay changed
# between runs, in one call), and once with every vehicle on a plain veth.
# - lockstep (the default), SIMULATED_S simulated seconds: lockstep waits each tick for every
#   agent's answer, so each tick should take at least the round trip, 2 x the delay. Prints each
#   run's tick-loop wall time, its real-time factor, the time per tick and that bound.
# - --realtime: the 150 s realtime scene of integration.realtime_success (SIMULATED_S is
#   ignored). Physics keeps the wall clock and applies v2's answers late. Prints each run's
#   outcome (success, l, contacts) and how physics applied the agents' outputs (fresh, late and
#   its largest lag, reused, missing).
# Asserts nothing. Needs root and ip netns.
#   tests/bench/slow_link_bench.sh [--realtime] BUILD_BIN [SIMULATED_S] [DELAYS_MS ...]
#   (defaults: 60 s; 0 1 5 ms in lockstep, 0 20 100 ms in realtime)
set -euo pipefail
mode=lockstep
if [ "${1:-}" = "--realtime" ]; then
  mode=realtime
  shift
fi
bin=$(cd "$1" && pwd)
simulated_s=${2:-60}
shift $(($# >= 2 ? 2 : $#))
delays=("$@")
if [ ${#delays[@]} -eq 0 ]; then
  if [ "$mode" = realtime ]; then delays=(0 20 100); else delays=(0 1 5); fi
fi
scene=(--set run.duration_s="$simulated_s")
[ "$mode" = realtime ] && scene=(--set "obstacles.0.center_m=[8,1.5,11.0]" --set run.duration_s=150)
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(dirname "$(dirname "$here")")
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$root/deploy/cyclonedds-loopback.xml}
if [ "$(id -u)" -ne 0 ] || ! ip netns list >/dev/null 2>&1; then
  echo "slow link bench: needs root and ip netns" >&2
  exit 2
fi
# shellcheck source=../integration/netns_lib.sh
. "$root/tests/integration/netns_lib.sh"
work=$(mktemp -d)
trap 'netns_remove; rm -rf "$work"' EXIT
netns_make "lv$$" 4 "$work/hosts-veth.yaml"
veth_base=$netns_base
netns_make "ls$$" 4 "$work/hosts-slow.yaml" 2 0
slow_base=$netns_base
relay=${netns_relays[-1]}
relay_log=$netns_relay_log
delay_file=$netns_delay_file

# set_delay MS: the relay's one-way delay, in effect when this returns.
set_delay() {
  local before
  before=$(grep -c 'delay now' "$relay_log" || true)
  echo "$1" >"$delay_file"
  kill -HUP "$relay"
  for _ in $(seq 100); do
    [ "$(grep -c 'delay now' "$relay_log" || true)" -gt "$before" ] && return 0
    sleep 0.02
  done
  echo "slow link bench: the relay did not take $1 ms" >&2
  exit 1
}
# run LABEL BASE HOSTS: one run (lockstep, or realtime with --realtime) with the launcher in BASE.
run() {
  mkdir -p "$work/$1"
  ip netns exec "$2" "$bin/shoal" run "$root/deploy/scenarios/paper.yaml" --mode "$mode" --no-plots --seed 1 \
    "${scene[@]}" --hosts "$3" --runs-dir "$work/$1" >"$work/$1.log" 2>&1 ||
    { tail -20 "$work/$1.log" >&2; echo "slow link bench: the $1 run failed" >&2; exit 1; }
}

echo "slow link bench: paper.yaml $mode, ${scene[*]}, v2's one-way delay ${delays[*]} ms," \
  "$(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
run veth "$veth_base" "$work/hosts-veth.yaml"
labels=(veth)
for ms in "${delays[@]}"; do
  set_delay "$ms"
  run "relay-$ms" "$slow_base" "$work/hosts-slow.yaml"
  labels+=("relay-$ms")
done
/usr/bin/python3 - "$work" "$mode" "${labels[@]}" <<'PY'
import csv, glob, json, math, os, statistics, sys
work, mode, labels = sys.argv[1], sys.argv[2], sys.argv[3:]
base = None
for label in labels:
    [folder] = glob.glob(os.path.join(work, label, "*", ""))
    if mode == "realtime":
        m = json.load(open(os.path.join(folder, "metrics.json")))
        j = json.load(open(os.path.join(folder, "realtime_jitter.json")))
        l = f"{m['l']:.3f} m" if isinstance(m.get("l"), (int, float)) else "-"
        print(f"{label}: success {m['success']}, l {l}, contact rows {(m.get('contacts') or {}).get('count')}; outputs of "
              f"{j['ticks']:.0f} ticks: fresh {j['outputs_fresh']:.0f}, late {j['outputs_late']:.0f} "
              f"(at most {j['outputs_max_lag_ticks']:.0f} ticks), reused {j['outputs_reused']:.0f}, "
              f"missing {j['outputs_missing']:.0f}; Tick lateness p99 {j['p99_ms']:.3f} ms")
        # How hard each vehicle works (mean |thrust| over 20–80 s, before the obstacle) and what its
        # weld carries: a control loop made unstable by the delay shows in both.
        thrust = {}
        for r in csv.DictReader(open(os.path.join(folder, "commands.csv"))):
            if r["agent"].startswith("v") and 20.0 <= float(r["t"]) <= 80.0:
                thrust.setdefault(r["agent"], []).append(math.hypot(*(float(r[f"thrust_{i}"]) for i in range(1, 9))))
        welds = m["welds"]["per_vehicle"]
        print("    mean |thrust| 20-80 s [N]: " + ", ".join(f"{a} {statistics.mean(v):.0f}" for a, v in sorted(thrust.items()))
              + "; weld force max [N]: " + ", ".join(f"{a} {w['max_force_n']:.0f}" for a, w in sorted(welds.items())))
        continue
    progress = json.load(open(os.path.join(folder, "progress.json")))
    ticks = progress["k"] + 1
    loop, sim = progress["wall_s"], progress["t"]
    base = base or loop
    per_tick_ms = loop / ticks * 1000
    bound = f"2 x delay = {2 * float(label.split('-')[1]):.1f} ms" if label != "veth" else "every link a veth"
    print(f"{label}: tick loop {loop:.2f} s ({sim / loop:.1f}x real time, ratio to veth {loop / base:.2f}), "
          f"{per_tick_ms:.2f} ms per tick ({bound})")
PY
