#!/usr/bin/env bash
# Benchmark: what a slow link to one host costs lockstep (docs/performance.md). The paper
# scenario in lockstep for SIMULATED_S simulated seconds across network namespaces (one per
# vehicle, tests/integration/netns_lib.sh), v2's link through tests/support/tap_delay.py, once
# per one-way delay in DELAYS_MS (the relay's delay changed between runs, in one call), and once
# with every vehicle on a plain veth. Lockstep waits each tick for every agent's answer, so each
# tick should take at least the round trip, 2 × the delay: the bench prints each run's tick-loop
# wall time, its real-time factor, the time per tick and that bound. Asserts nothing about speed.
# Needs root and ip netns.
#   tests/bench/slow_link_bench.sh BUILD_BIN [SIMULATED_S] [DELAYS_MS ...]   (default 60, 0 1 5)
set -euo pipefail
bin=$(cd "$1" && pwd)
simulated_s=${2:-60}
shift $(($# >= 2 ? 2 : $#))
delays=("$@")
[ ${#delays[@]} -gt 0 ] || delays=(0 1 5)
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
# run LABEL BASE HOSTS: one lockstep run with the launcher in BASE.
run() {
  mkdir -p "$work/$1"
  ip netns exec "$2" "$bin/shoal" run "$root/deploy/scenarios/paper.yaml" --mode lockstep --no-report --seed 1 \
    --set run.duration_s="$simulated_s" --hosts "$3" --runs-dir "$work/$1" >"$work/$1.log" 2>&1 ||
    { tail -20 "$work/$1.log" >&2; echo "slow link bench: the $1 run failed" >&2; exit 1; }
}

echo "slow link bench: paper.yaml lockstep, run.duration_s=$simulated_s, v2's one-way delay ${delays[*]} ms," \
  "$(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
run veth "$veth_base" "$work/hosts-veth.yaml"
labels=(veth)
for ms in "${delays[@]}"; do
  set_delay "$ms"
  run "relay-$ms" "$slow_base" "$work/hosts-slow.yaml"
  labels+=("relay-$ms")
done
/usr/bin/python3 - "$work" "${labels[@]}" <<'PY'
import glob, json, os, sys
work, labels = sys.argv[1], sys.argv[2:]
base = None
for label in labels:
    [folder] = glob.glob(os.path.join(work, label, "*", ""))
    progress = json.load(open(os.path.join(folder, "progress.json")))
    ticks = progress["k"] + 1
    loop, sim = progress["wall_s"], progress["t"]
    base = base or loop
    per_tick_ms = loop / ticks * 1000
    bound = f"2 x delay = {2 * float(label.split('-')[1]):.1f} ms" if label != "veth" else "every link a veth"
    print(f"{label}: tick loop {loop:.2f} s ({sim / loop:.1f}x real time, ratio to veth {loop / base:.2f}), "
          f"{per_tick_ms:.2f} ms per tick ({bound})")
PY
