# shellcheck shell=bash
# Several hosts on one machine (issue 16), sourced by mission_hosts.sh and
# tests/bench/transport_bench.sh: network namespaces this script makes and removes — one "base"
# (the launcher, physics, comms, the ROSV) with a bridge, one per vehicle with a veth on that
# bridge — with TEST-NET-2 addresses (198.51.100.0/24) that exist only inside them, and the
# placement file for `shoal run --hosts`. Needs root and ip netns.

netns_namespaces=()

# netns_make TAG VEHICLES HOSTS_FILE: sets netns_base (the base namespace's name). Each call
# makes a set of its own (another TAG); netns_remove removes every set.
netns_make() {
  local tag=$1 vehicles=$2 hosts=$3 i ns place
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
    ip -n "$netns_base" link add "vb$i" type veth peer name "va$i" netns "$ns"
    ip -n "$netns_base" link set "vb$i" master br0 up
    ip -n "$ns" addr add "198.51.100.$((10 + i))/24" dev "va$i"
    ip -n "$ns" link set "va$i" up
    echo "  - {name: v$i, address: 198.51.100.$((10 + i)), exec: [ip, netns, exec, $ns]}" >>"$hosts"
    place+="v$i: v$i, "
  done
  echo "launcher_host: base" >>"$hosts"
  echo "${place%, }}" >>"$hosts"
  for i in $(seq 0 $((vehicles - 1))); do
    for _ in $(seq 100); do ip -n "$tag-v$i" link show "va$i" | grep -q "state UP" && break; sleep 0.05; done
  done
}

# netns_remove: ends every process left in the namespaces, then removes them (and their veths).
netns_remove() {
  local ns
  for ns in "${netns_namespaces[@]}"; do
    ip netns pids "$ns" 2>/dev/null | xargs -r kill -KILL 2>/dev/null || true
    ip netns del "$ns" 2>/dev/null || true
  done
}

# netns_remove_stale PREFIX: removes the namespaces PREFIX<pid>-* of a pid that is gone (a run
# killed without its trap: ctest's timeout sends SIGKILL), and what still runs in them.
netns_remove_stale() {
  local ns pid
  for ns in $(ip netns list | awk '{ print $1 }'); do
    [[ $ns =~ ^$1([0-9]+)- ]] || continue
    pid=${BASH_REMATCH[1]}
    kill -0 "$pid" 2>/dev/null && continue
    echo "removing namespace $ns of a run that is gone (pid $pid)" >&2
    ip netns pids "$ns" 2>/dev/null | xargs -r kill -KILL 2>/dev/null || true
    ip netns del "$ns" 2>/dev/null || true
  done
}

# netns_rx_packets I [BASE]: packets that came in from vehicle I's namespace on its veth's base
# end (in BASE, default the last set's).
netns_rx_packets() {
  ip -n "${2:-$netns_base}" -s -j link show "vb$1" |
    /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)[0]['stats64']['rx']['packets'])"
}
