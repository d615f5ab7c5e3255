#!/usr/bin/env bash
# No DDS packet leaves through any interface but lo.
# In a network namespace of its own with lo and a multicast-capable veth interface, the
# lockstep probe runs while tcpdump watches the veth for RTPS packets:
#   1. with Cyclone's default configuration (the control): packets must appear, which proves
#      the capture would have seen a leak;
#   2. with deploy/cyclonedds-loopback.xml through CYCLONEDDS_URI: not one packet may appear;
#   3. with CYCLONEDDS_URI unset (shoal's processes then use the loopback config compiled
#      into them): not one packet may appear.
# Needs root (ip netns) and tcpdump; exits 77 (skipped) without them.
set -euo pipefail
bin=$1      # build/bin
config=$2   # deploy/cyclonedds-loopback.xml

if [ "$(id -u)" -ne 0 ] || ! command -v tcpdump >/dev/null || ! command -v ip >/dev/null; then
  echo "skipped: needs root, ip and tcpdump"; exit 77
fi

ns=shoal-leak-$$
work=$(mktemp -d)
cleanup() {
  ip netns pids "$ns" 2>/dev/null | xargs -r kill -9 2>/dev/null || true
  ip netns del "$ns" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

ip netns add "$ns"
ip -n "$ns" link set lo up
# A veth pair with both ends inside the namespace: what is sent on net0 arrives on net1 and
# stops there. TEST-NET-1 address: nothing answers, nothing leaves the namespace.
ip -n "$ns" link add net0 type veth peer name net1
ip -n "$ns" addr add 192.0.2.1/24 dev net0
ip -n "$ns" link set net1 up
ip -n "$ns" link set net0 up multicast on
ip -n "$ns" route add 224.0.0.0/4 dev net0
# Wait until the kernel calls net0 operational, or Cyclone's defaults may pass it over.
for _ in $(seq 100); do ip -n "$ns" link show net0 | grep -q "state UP" && break; sleep 0.05; done

# run_probe <label> <CYCLONEDDS_URI, or "unset">: 7 processes, 50 ticks, domain 1 of this namespace.
run_probe() {
  local label=$1 uri=$2 dir=$work/$1
  local envs=(env CYCLONEDDS_URI="$uri")
  [ "$uri" = unset ] && envs=(env -u CYCLONEDDS_URI)
  mkdir -p "$dir"
  ip netns exec "$ns" tcpdump -i net0 -n -U -w "$dir/capture.pcap" 'udp[8:4] = 0x52545053' 2>"$dir/tcpdump.err" &
  local dump=$!
  for _ in $(seq 100); do grep -q "listening" "$dir/tcpdump.err" 2>/dev/null && break; sleep 0.05; done
  local pids=()
  for r in 0 1 2 3 4 5; do
    ip netns exec "$ns" "${envs[@]}" "$bin/shoal-test-follower" --replica "$r" --domain 1 \
      --run-dir "$dir" --watchdog-s 20 >"$dir/f$r.log" 2>&1 &
    pids+=($!)
  done
  # The leader also traces Cyclone's configuration: which interfaces it selected.
  # (Not for "unset": any URI would replace the compiled-in config under test.)
  local leader_env=("${envs[@]}")
  [ "$uri" = unset ] || leader_env=(env CYCLONEDDS_URI="$uri,<Tracing><Verbosity>config</Verbosity><OutputFile>$dir/cyclone-leader.log</OutputFile></Tracing>")
  ip netns exec "$ns" "${leader_env[@]}" "$bin/shoal-test-leader" --domain 1 --ticks 50 \
    --run-dir "$dir" --watchdog-s 20 >"$dir/leader.log" 2>&1 || { echo "$label: probe failed" >&2; cat "$dir/leader.log" >&2; exit 1; }
  echo "$label: $(grep -m1 'selected interfaces' "$dir/cyclone-leader.log" 2>/dev/null | sed 's/.*selected/selected/')" >&2
  wait "${pids[@]}"
  sleep 0.5
  kill -INT "$dump"; wait "$dump" || true
  tcpdump -r "$dir/capture.pcap" -n 2>/dev/null | wc -l
}

# The control may be retried: it only has to show once that the capture sees Cyclone's
# default traffic (a just-created veth can be passed over while it settles). The pinned run
# is never retried.
control=0
for attempt in 1 2 3; do
  # A non-empty inline config that changes nothing about the network: Cyclone's defaults.
  control=$(run_probe "control-$attempt" "<Tracing><Verbosity>warning</Verbosity><OutputFile>stderr</OutputFile></Tracing>")
  [ "$control" -gt 0 ] && break
done
pinned=$(run_probe pinned "file://$config")
unset_uri=$(run_probe unset unset)
echo "RTPS packets on net0: pinned config $pinned, CYCLONEDDS_URI unset $unset_uri, default config (control) $control"
[ "$control" -gt 0 ] || { echo "FAIL: the control run sent nothing on net0, so the capture proves nothing"; exit 1; }
[ "$pinned" -eq 0 ] || { echo "FAIL: DDS traffic left through net0 with the loopback config"; exit 1; }
[ "$unset_uri" -eq 0 ] || { echo "FAIL: DDS traffic left through net0 with CYCLONEDDS_URI unset"; exit 1; }
echo "ok: no DDS packet left through any interface but lo"
