# shellcheck shell=bash
# Several hosts on one machine (issue 16), sourced by mission_hosts.sh and
# tests/bench/transport_bench.sh: network namespaces this script makes and removes — one "base"
# (the launcher, physics, comms, the ROSV) with a bridge, one per vehicle with a veth on that
# bridge — with TEST-NET-2 addresses (198.51.100.0/24) that exist only inside them, and the
# placement file for `shoal run --hosts`. Needs root and ip netns.

netns_namespaces=()
netns_relays=()
netns_files=()
netns_lib_dir=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

# netns_make TAG VEHICLES HOSTS_FILE [SLOW DELAY_MS]: sets netns_base (the base namespace's
# name). Each call makes a set of its own (another TAG); netns_remove removes every set. Vehicle
# SLOW (an index), when given, is linked through tests/support/tap_delay.py instead of a veth: a
# link with a one-way delay of DELAY_MS (the kernel here has no sch_netem to delay a veth).
netns_make() {
  local tag=$1 vehicles=$2 hosts=$3 slow=${4:-} delay_ms=${5:-0} i ns place
  netns_base=$tag-base
  netns_namespaces+=("$netns_base")
  ip netns add "$netns_base"
  ip -n "$netns_base" link set lo up
  ip -n "$netns_base" link add br0 type bridge
  ip -n "$netns_base" addr add 198.51.100.1/24 dev br0
  ip -n "$netns_base" link set br0 up
  printf 'hosts:\n  - {name: base, address: 198.51.100.1}\n' >"$hosts"
  place="place: {"
  for i in $(seq 0 $((vehicles - 1))); do
    ns=$tag-v$i
    netns_namespaces+=("$ns")
    ip netns add "$ns"
    ip -n "$ns" link set lo up
    if [ "$i" = "$slow" ]; then
      netns_slow_link "$tag" "$i" "$ns" "$delay_ms"
    else
      ip -n "$netns_base" link add "vb$i" type veth peer name "va$i" netns "$ns"
      ip -n "$netns_base" link set "vb$i" master br0 up
      ip -n "$ns" addr add "198.51.100.$((10 + i))/24" dev "va$i"
      ip -n "$ns" link set "va$i" up
    fi
    echo "  - {name: v$i, address: 198.51.100.$((10 + i)), exec: [ip, netns, exec, $ns]}" >>"$hosts"
    place+="v$i: v$i, "
  done
  echo "launcher_host: base" >>"$hosts"
  echo "${place%, }}" >>"$hosts"
  for i in $(seq 0 $((vehicles - 1))); do
    # Carrier on: a veth says "state UP", a tap (the slow link) "state UNKNOWN"; both LOWER_UP.
    for _ in $(seq 100); do ip -n "$tag-v$i" link show "va$i" | grep -q "LOWER_UP" && break; sleep 0.05; done
  done
}

# netns_slow_link TAG I NS DELAY_MS: vehicle I's link through the delaying relay; its delay
# file and log are /tmp/netns-TAG-vI.{delay,log} (the relay's own, removed by netns_remove).
netns_slow_link() {
  local tag=$1 i=$2 ns=$3
  netns_delay_file=/tmp/netns-$tag-v$i.delay
  netns_relay_log=/tmp/netns-$tag-v$i.log
  netns_files+=("$netns_delay_file" "$netns_relay_log")
  echo "$4" >"$netns_delay_file"
  /usr/bin/python3 "$netns_lib_dir/../support/tap_delay.py" --near-ns "$netns_base" --near-name "vb$i" \
    --bridge br0 --far-ns "$ns" --far-name "va$i" --address "198.51.100.$((10 + i))/24" \
    --delay-file "$netns_delay_file" >"$netns_relay_log" 2>&1 &
  netns_relays+=("$!")
  for _ in $(seq 100); do grep -q '^ready' "$netns_relay_log" && return 0; sleep 0.05; done
  cat "$netns_relay_log" >&2
  echo "netns_lib: the delaying relay of v$i never came up" >&2
  return 1
}

# netns_remove: ends every process left in the namespaces and the relays, then removes them
# (and their veths and taps).
netns_remove() {
  local ns pid file
  for pid in "${netns_relays[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${netns_relays[@]}"; do wait "$pid" 2>/dev/null || true; done
  for file in "${netns_files[@]}"; do
    case $file in *.log) grep -h '^tap_delay: .* frames' "$file" >&2 || true ;; esac
    rm -f "$file"
  done
  for ns in "${netns_namespaces[@]}"; do
    ip netns pids "$ns" 2>/dev/null | xargs -r kill -KILL 2>/dev/null || true
    ip netns del "$ns" 2>/dev/null || true
  done
}

# netns_remove_stale PREFIX: removes the namespaces PREFIX<pid>-* and PREFIX<pid><letters>-* (a
# test's further sets) of a pid that is gone (a run killed without its trap: ctest's timeout
# sends SIGKILL), and what still runs in them.
netns_remove_stale() {
  local ns pid
  for ns in $(ip netns list | awk '{ print $1 }'); do
    [[ $ns =~ ^$1([0-9]+)[a-z]*- ]] || continue
    pid=${BASH_REMATCH[1]}
    kill -0 "$pid" 2>/dev/null && continue
    echo "removing namespace $ns of a run that is gone (pid $pid)" >&2
    ip netns pids "$ns" 2>/dev/null | xargs -r kill -KILL 2>/dev/null || true
    ip netns del "$ns" 2>/dev/null || true
    rm -f "/tmp/netns-$ns.delay" "/tmp/netns-$ns.log"  # a slow link's files (netns_slow_link)
  done
}

# netns_rx_packets I [BASE]: packets that came in from vehicle I's namespace on its veth's base
# end (in BASE, default the last set's).
netns_rx_packets() {
  ip -n "${2:-$netns_base}" -s -j link show "vb$1" |
    /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)[0]['stats64']['rx']['packets'])"
}
