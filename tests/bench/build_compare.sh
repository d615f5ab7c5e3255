#!/usr/bin/env bash
# Benchmark: the cost of a change, two builds run interleaved in one call (issue 28: "the cost
# before and after"). Each build runs its own source tree's deploy/scenarios/paper.yaml (a build
# reads only the scenario keys it knows) for SIMULATED_S simulated seconds, inprocess and
# lockstep, REPS times, alternating A, B, A, B, ... so that the machine's drift (up to 1.5x from
# day to day, and within a call) falls on both alike. Prints every run's wall time and real-time
# factor, then the medians and the ratios B / A of the medians. Asserts nothing about speed
# (docs/performance.md); fails only when a run does not finish.
#   tests/bench/build_compare.sh SOURCE_A BUILD_A_BIN SOURCE_B BUILD_B_BIN [SIMULATED_S] [REPS]
set -euo pipefail
if [ $# -lt 4 ]; then
  sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
fi
src_a=$(cd "$1" && pwd)
bin_a=$(cd "$2" && pwd)
src_b=$(cd "$3" && pwd)
bin_b=$(cd "$4" && pwd)
simulated_s=${5:-120}
reps=${6:-3}
for bin in "$bin_a" "$bin_b"; do
  [ -x "$bin/shoal" ] || { echo "build_compare: no shoal in $bin" >&2; exit 2; }
done
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(dirname "$(dirname "$here")")
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$root/deploy/cyclonedds-loopback.xml}
work=$(mktemp -d)
trap '[ -n "${SHOAL_BENCH_KEEP:-}" ] || rm -rf "$work"' EXIT

label() { git -C "$1" log -1 --format=%h 2>/dev/null || echo "$1"; }
echo "build compare: A = $(label "$src_a") ($bin_a), B = $(label "$src_b") ($bin_b)"
echo "  paper.yaml of each tree, run.duration_s=$simulated_s, $reps repetitions, $(nproc) cores," \
     "load average $(cut -d' ' -f1-3 /proc/loadavg)"

results=$work/results.txt
: > "$results"
domain=200  # one DDS domain per lockstep run (both builds take --domain)
for ((rep = 1; rep <= reps; rep++)); do
  for mode in inprocess lockstep; do
    for side in A B; do
      if [ $side = A ]; then src=$src_a bin=$bin_a; else src=$src_b bin=$bin_b; fi
      runs=$work/runs-$side-$mode-$rep
      args=(run "$src/deploy/scenarios/paper.yaml" --mode "$mode" --no-plots --runs-dir "$runs"
            --set "run.duration_s=$simulated_s")
      [ $mode = lockstep ] && args+=(--domain "$((domain++))")
      start=$(date +%s.%N)
      if ! "$bin/shoal" "${args[@]}" > "$work/log" 2>&1; then
        echo "build_compare: $side $mode run $rep failed:" >&2
        tail -20 "$work/log" >&2
        exit 1
      fi
      end=$(date +%s.%N)
      wall=$(python3 -c "print($end - $start)")
      printf '%s %s %d %.3f\n' "$side" "$mode" "$rep" "$wall" >> "$results"
      printf '  %s %-9s run %d: %6.2f s wall, real-time factor %5.1f\n' "$side" "$mode" "$rep" "$wall" \
             "$(python3 -c "print($simulated_s / $wall)")"
    done
  done
done

python3 - "$results" "$simulated_s" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
sim = float(sys.argv[2])
med = {}
for side in "AB":
    for mode in ("inprocess", "lockstep"):
        med[side, mode] = statistics.median(float(r[3]) for r in rows if r[0] == side and r[1] == mode)
print("| mode | A wall (RTF) | B wall (RTF) | B / A |")
print("|---|---|---|---|")
for mode in ("inprocess", "lockstep"):
    a, b = med["A", mode], med["B", mode]
    print(f"| {mode} | {a:.2f} s ({sim / a:.1f}x) | {b:.2f} s ({sim / b:.1f}x) | {b / a:.3f} |")
for side in "AB":
    print(f"lockstep / inprocess, {side}: {med[side, 'lockstep'] / med[side, 'inprocess']:.3f}")
PY
