#!/usr/bin/env bash
# Several hosts (issue 16, docs/deploy.md "Several hosts"), as network namespaces this test
# makes and removes: one "base" namespace for the launcher, physics, comms and the ROSV, one
# per vehicle, each vehicle's veth on a bridge in base, TEST-NET-2 addresses (198.51.100.0/24)
# that exist only inside them. `shoal run --hosts` places every vehicle in its own namespace;
# each host has its own Cyclone config (its interface, every host a peer).
#   1. The paper scenario in lockstep across the namespaces succeeds with the records of the
#      same run inprocess (lockstep = inprocess bit for bit, integration.mission_determinism),
#      and its DDS traffic crossed every vehicle's veth.
#   2. The 150 s realtime scene of integration.realtime_success across a third set of
#      namespaces in which v2's link is 20 ms slower each way (tests/support/tap_delay.py: the
#      kernel here has no sch_netem to delay a veth) still succeeds; physics applies v2's outputs
#      a tick or two late, and counts them late, not reused.
#   3. Realtime, v2's veth cut at t ~ 5 s: physics loses v2's writers once its participant's
#      lease (10 s) runs out, and handles it as a dead agent (agent_exit, vehicle held); the run
#      goes on to its end. In a second set of namespaces of its own, while 2 runs (both are
#      paced by the wall clock and use little CPU; together they save CI ~35 s).
# Needs root and ip netns; exits 77 (skipped) without them. Usage: mission_hosts.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$(cd "$2" && pwd)
if [ "$(id -u)" -ne 0 ] || ! command -v ip >/dev/null || ! ip netns list >/dev/null 2>&1; then
  echo "skipped: needs root and ip netns"; exit 77
fi
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"
# shellcheck source=netns_lib.sh
. "$src/tests/integration/netns_lib.sh"

vehicles=4
hosts=$work/hosts.yaml
trap 'mission_cleanup || true; netns_remove' EXIT
# A run of this test that ctest killed (SIGKILL: no trap) left its namespaces: remove them.
netns_remove_stale sh
netns_make "sh$$" "$vehicles" "$hosts"
base_ns=$netns_base
rx_packets() { netns_rx_packets "$1" "$base_ns"; }
# The second set, for the cut (3): its own base, bridge and veths.
hosts_cut=$work/hosts-cut.yaml
netns_make "sh$$c" "$vehicles" "$hosts_cut"
cut_ns=$netns_base
# The third set, for the slow link (2): v2 behind a relay that delays each frame 20 ms.
hosts_slow=$work/hosts-slow.yaml
netns_make "sh$$d" "$vehicles" "$hosts_slow" 2 20
slow_ns=$netns_base

# in_base LABEL LIMIT ARGS...: run_mission, the launcher inside the base namespace.
in_base() {
  local label=$1 limit=$2
  shift 2
  run_mission "$label" "$limit" "$@" --hosts "$hosts"
}
# run_mission starts "$bin/shoal": for the launcher in base, $bin is a folder whose `shoal`
# enters the namespace first.
bin_real=$bin
mkdir -p "$work/wrap"
printf '#!/bin/sh\nexec ip netns exec %s %s/shoal "$@"\n' "$base_ns" "$bin_real" >"$work/wrap/shoal"
chmod +x "$work/wrap/shoal"
mkdir -p "$work/wrap-slow"
printf '#!/bin/sh\nexec ip netns exec %s %s/shoal "$@"\n' "$slow_ns" "$bin_real" >"$work/wrap-slow/shoal"
chmod +x "$work/wrap-slow/shoal"
mkdir -p "$work/wrap-cut"
printf '#!/bin/sh\nexec ip netns exec %s %s/shoal "$@"\n' "$cut_ns" "$bin_real" >"$work/wrap-cut/shoal"
chmod +x "$work/wrap-cut/shoal"
bin=$work/wrap

# 1. Lockstep: the paper scenario, across the namespaces and inprocess.
before=()
for i in $(seq 0 $((vehicles - 1))); do before+=("$(rx_packets "$i")"); done
in_base lockstep 120 "$src/deploy/scenarios/paper.yaml" --mode lockstep --seed 1
[ "$run_rc" -eq 0 ] || { show_log "$work/lockstep.log"; fail "the lockstep run across namespaces exited $run_rc"; }
hosts_dir=$run_dir
for i in $(seq 0 $((vehicles - 1))); do
  crossed=$(($(rx_packets "$i") - before[i]))
  echo "v$i's veth: $crossed packets from v$i's namespace during the run"
  [ "$crossed" -gt 1000 ] || fail "only $crossed packets crossed v$i's veth: did v$i run in its namespace?"
done
bin=$bin_real
run_mission inprocess 120 "$src/deploy/scenarios/paper.yaml" --mode inprocess --seed 1 --no-report
[ "$run_rc" -eq 0 ] || { show_log "$work/inprocess.log"; fail "the inprocess run exited $run_rc"; }
for table in truth.csv commands.csv estimates.csv contacts.csv comms.csv; do
  cmp -s "$hosts_dir/$table" "$run_dir/$table" || fail "$table across namespaces differs from inprocess"
done
/usr/bin/python3 - "$hosts_dir" <<'PY'
import json, sys
m = json.load(open(f"{sys.argv[1]}/metrics.json"))
manifest = json.load(open(f"{sys.argv[1]}/manifest.json"))
print(f"lockstep across namespaces: success {m['success']}, l = {m['l']} m, real-time factor {manifest['real_time_factor']:.2f}")
assert m["success"] is True, f"the paper scenario across namespaces did not succeed: {m['failure_reasons']}"
PY
grep -q "198.51.100.12" "$hosts_dir/dds/v2.xml" || fail "v2's Cyclone config does not name its address"
echo "ok: the paper scenario across namespaces succeeds with the records of inprocess"

# 3. Realtime, v2's namespace cut off mid-run: in the second set of namespaces, in the
# background while 2 runs; its output goes to cut.out, its verdict is its exit status.
cut_off() {
mkdir -p "$work/cut"
timeout -k 10 120 "$work/wrap-cut/shoal" run "$src/deploy/scenarios/paper.yaml" --mode realtime --no-report --seed 1 \
  --set run.duration_s=25 --hosts "$hosts_cut" --runs-dir "$work/cut" >"$work/cut.log" 2>&1 &
launcher=$!
# simulated_t RUNS_DIR: the t physics' progress.json last gave, or nothing yet.
simulated_t() {
  local dir
  dir=$(find_run_dir "$1" 2>/dev/null) || return 0
  sed -n 's/.*"t":\([0-9.]*\).*/\1/p' "$dir/progress.json" 2>/dev/null || true
}
cut_at=""
for _ in $(seq 1 600); do
  kill -0 "$launcher" 2>/dev/null || { show_log "$work/cut.log"; fail "the run to cut ended before t = 5 s"; }
  cut_at=$(simulated_t "$work/cut")
  [ -n "$cut_at" ] && [ "${cut_at%%.*}" -ge 5 ] && break
  sleep 0.1
done
[ -n "$cut_at" ] && [ "${cut_at%%.*}" -ge 5 ] || { show_log "$work/cut.log"; fail "the run to cut never reached t = 5 s"; }
ip -n "$cut_ns" link set vb2 down
cut_dir=$(find_run_dir "$work/cut")
echo "v2's veth cut at t = $cut_at s"
cut_rc=0
wait "$launcher" || cut_rc=$?
/usr/bin/python3 - "$cut_dir" "$cut_at" "$cut_rc" <<'PY'
import csv, json, sys
run, cut_at, rc = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
rows = [r for r in csv.DictReader(open(f"{run}/faults.csv")) if r["kind"] == "agent_exit"]
progress = json.load(open(f"{run}/progress.json"))
for r in rows:
    print(f"  t {float(r['t']):6.2f} s {r['subject']}: {r['description']}")
v2 = [r for r in rows if r["subject"] == "v2"]
assert v2, "physics never took v2 out of the live set"
lost_after = float(v2[0]["t"]) - cut_at
print(f"v2 cut at {cut_at:.2f} s, out of the live set at {float(v2[0]['t']):.2f} s (+{lost_after:.2f} s); "
      f"the run reached t = {progress['t']} s; shoal run exit {rc}")
assert "was lost" in v2[0]["description"], f"v2 left for another reason: {v2[0]['description']}"
assert 5.0 <= lost_after <= 15.0, f"v2 was taken out {lost_after:.2f} s after the cut (the lease is 10 s)"
assert not [r for r in rows if r["subject"] != "v2"], "another agent left too"
assert progress["k"] == progress["last_k"], f"the run stopped at tick {progress['k']} of {progress['last_k']}"
assert rc == 0, f"shoal run exited {rc} (run.on_vehicle_death is continue: the run must end as usual)"
PY
echo "ok: a namespace cut off mid-run is lost after the lease and handled as a dead agent"
}
cut_off >"$work/cut.out" 2>&1 &
cut_pid=$!

# 2. The realtime scene, v2's link 20 ms slower each way (the third set).
bin=$work/wrap-slow
run_mission realtime 300 "$src/deploy/scenarios/paper.yaml" --mode realtime --no-plots \
  --set "obstacles.0.center_m=[8,1.5,11.0]" --set run.duration_s=150 --hosts "$hosts_slow"
[ "$run_rc" -eq 0 ] || { show_log "$work/realtime.log"; fail "the realtime run across namespaces exited $run_rc"; }
/usr/bin/python3 - "$run_dir" <<'PY'
import json, sys
m = json.load(open(f"{sys.argv[1]}/metrics.json"))
j = json.load(open(f"{sys.argv[1]}/realtime_jitter.json"))
ticks = int(j["ticks"])
print(f"realtime across namespaces, v2's link +20 ms each way: success {m['success']}, l = {m['l']} m, "
      f"jitter p99 {j['p99_ms']:.3f} ms; outputs of {ticks} ticks: fresh {j['outputs_fresh']:.0f}, "
      f"late {j['outputs_late']:.0f} (at most {j['outputs_max_lag_ticks']:.0f} ticks), "
      f"reused {j['outputs_reused']:.0f}, missing {j['outputs_missing']:.0f}")
assert m["success"] is True, f"the realtime scene with a slow link did not succeed: {m['failure_reasons']}"
# v2's answer to Tick k comes back 40 ms (two ticks) after physics sent it: it is applied late
# nearly every tick, and it is a new output each time, not the last one again.
assert j["outputs_late"] >= 0.8 * ticks, f"only {j['outputs_late']:.0f} late outputs in {ticks} ticks: was v2's link slow?"
assert 1 <= j["outputs_max_lag_ticks"] <= 5, f"outputs lagged up to {j['outputs_max_lag_ticks']:.0f} ticks"
assert j["outputs_reused"] <= 0.1 * ticks, f"{j['outputs_reused']:.0f} outputs reused: late ones counted as reused?"
PY
echo "ok: the realtime scene across namespaces with v2's link 20 ms slower each way succeeds"

cut_status=0
wait "$cut_pid" || cut_status=$?
cat "$work/cut.out"
[ "$cut_status" -eq 0 ] || fail "the cut-off check failed (above)"
