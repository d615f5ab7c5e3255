#!/usr/bin/env bash
# Benchmark: the lockstep barrier round trip (leader Tick -> all 6 followers answered) over
# DDS on loopback, beside `ddsperf ping` waiting for 6 `ddsperf pong` on the same machine in
# the same run. Prints its figures; asserts nothing about speed (docs/performance.md).
#   tests/bench/barrier_roundtrip.sh BUILD_BIN [TICKS]
set -euo pipefail
bin=$1
ticks=${2:-5000}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$(dirname "$(dirname "$here")")/deploy/cyclonedds-loopback.xml}
work=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; [ -n "${SHOAL_BENCH_KEEP:-}" ] || rm -rf "$work"' EXIT

# A domain id of our own for the whole benchmark (held by a lock on its lock file).
lockdir=${SHOAL_DOMAIN_LOCK_DIR:-${TMPDIR:-/tmp}/shoal-domains}
mkdir -p "$lockdir"
domain=
for id in $(seq 232 -1 1); do
  exec {fd}>"$lockdir/domain-$id.lock"
  if flock -n "$fd"; then domain=$id; break; fi
  exec {fd}>&-
done
[ -n "$domain" ] || { echo "no free DDS domain id"; exit 1; }

percentiles() {  # file of nanoseconds -> "p50 X us p99 Y us (n N)"
  sort -n "$1" | awk '{a[NR]=$1} END {printf "p50 %.1f us  p99 %.1f us  (n %d)", a[int(NR*0.50)]/1000, a[int(NR*0.99)]/1000, NR}'
}

probe() {  # probe LABEL FOLLOWER_FLAGS
  local dir=$work/$1
  mkdir -p "$dir"
  for r in 0 1 2 3 4 5; do "$bin/shoal-test-follower" --replica "$r" --domain "$domain" --run-dir "$dir" $2 >"$dir/f$r.log" 2>&1 & done
  "$bin/shoal-test-leader" --domain "$domain" --ticks "$ticks" --run-dir "$dir" --timing "$dir/rt.txt" >"$dir/leader.log" 2>&1
  wait
  tail -n +101 "$dir/rt.txt" > "$dir/rt-steady.txt"   # drop the first 100 ticks (warm-up)
  echo "shoal barrier, $1: $(percentiles "$dir/rt-steady.txt")"
}

probe "bare (followers answer at once)" --independent
probe "probe (followers also wait for each other's previous outputs)" ""

# ddsperf: one ping that sends the next ping once all 6 pongs answered (waitset, as shoal).
for i in 1 2 3 4 5 6; do ddsperf -i "$domain" -D 8 pong waitset >"$work/pong$i.log" 2>&1 & done
ddsperf -i "$domain" -D 6 -Qminmatch:6 -Qinitwait:5 ping waitset >"$work/ping.log" 2>&1 || true
wait
# Each line is one pong's round trips over one second; with ping waiting for all six, one
# round of all six takes 1 s / cnt.
awk '/ size / && / 50% / {
       for (i = 1; i <= NF; ++i) { if ($i == "50%") p50 = $(i+1); if ($i == "99%") p99 = $(i+1); if ($i == "cnt") cnt = $(i+1) }
       sub("us", "", p50); sub("us", "", p99);
       if (p50 + 0 > worst50[$2]) worst50[$2] = p50 + 0; if (p99 + 0 > worst99[$2]) worst99[$2] = p99 + 0; cnt2[$2] = cnt }
     END { n = 0; for (t in worst50) { if (t + 0 < 2) continue; s50 += worst50[t]; s99 += worst99[t]; sr += 1e6 / cnt2[t]; n++ }
           if (n == 0) { print "ddsperf: no statistics (see ping log)"; exit }
           printf "ddsperf ping, 6 pongs (waitset): slowest pong p50 %.1f us  p99 %.1f us; one round of all six %.1f us (mean over %d s)\n", s50 / n, s99 / n, sr / n, n }' "$work/ping.log"
