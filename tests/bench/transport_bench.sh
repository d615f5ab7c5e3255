#!/usr/bin/env bash
# Benchmark: what DDS Security costs (issue 16, docs/performance.md). The paper scenario in
# lockstep for SIMULATED_S simulated seconds, with and without `--secure`, interleaved REPEATS
# times in one call (the machine's speed drifts between calls, not within one). Prints each
# run's end-to-end wall time (the secure one includes making its CA and 11 identities), its
# tick loop's wall time (physics' progress.json: after the start gate), both real-time factors,
# and the ratio secure / plain of the medians. Asserts nothing about speed.
#   tests/bench/secure_bench.sh BUILD_BIN [SIMULATED_S] [REPEATS]
set -euo pipefail
bin=$(cd "$1" && pwd)
simulated_s=${2:-120}
repeats=${3:-3}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(dirname "$(dirname "$here")")
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$root/deploy/cyclonedds-loopback.xml}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "secure bench: paper.yaml lockstep, run.duration_s=$simulated_s, $repeats x 2 runs, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
for i in $(seq "$repeats"); do
  for variant in plain secure; do
    extra=()
    [ "$variant" = secure ] && extra=(--secure)
    out=$work/$variant-$i
    mkdir -p "$out"
    "$bin/shoal" run "$root/deploy/scenarios/paper.yaml" --mode lockstep --no-report --seed 1 \
      --set run.duration_s="$simulated_s" "${extra[@]}" --runs-dir "$out" >"$out.log" 2>&1 ||
      { tail -20 "$out.log" >&2; echo "secure bench: the $variant run $i failed" >&2; exit 1; }
  done
done
/usr/bin/python3 - "$work" "$repeats" <<'PY'
import glob, json, os, statistics, sys
work, repeats = sys.argv[1], int(sys.argv[2])
runs = {"plain": [], "secure": []}
for variant in runs:
    for i in range(1, repeats + 1):
        [folder] = glob.glob(os.path.join(work, f"{variant}-{i}", "*", ""))
        manifest = json.load(open(os.path.join(folder, "manifest.json")))
        progress = json.load(open(os.path.join(folder, "progress.json")))
        run = {"wall": manifest["wall_time_s"], "loop": progress["wall_s"], "sim": progress["t"]}
        runs[variant].append(run)
        print(f"{variant} {i}: end to end {run['wall']:.2f} s ({run['sim'] / run['wall']:.1f}x), "
              f"tick loop {run['loop']:.2f} s ({run['sim'] / run['loop']:.1f}x)")
med = {v: {k: statistics.median(r[k] for r in rs) for k in ("wall", "loop")} for v, rs in runs.items()}
print(f"median plain: end to end {med['plain']['wall']:.2f} s, tick loop {med['plain']['loop']:.2f} s")
print(f"median secure: end to end {med['secure']['wall']:.2f} s, tick loop {med['secure']['loop']:.2f} s")
print(f"ratio secure / plain: end to end {med['secure']['wall'] / med['plain']['wall']:.3f}, "
      f"tick loop {med['secure']['loop'] / med['plain']['loop']:.3f}")
PY
