#!/usr/bin/env bash
# Benchmark: what the transport costs (issue 16, docs/performance.md). The paper scenario in
# lockstep for SIMULATED_S simulated seconds on loopback and, as root, across network namespaces
# (one per vehicle, tests/integration/netns_lib.sh), each plain and with --secure, interleaved
# REPEATS times in one call (the machine's speed drifts between calls, not within one). Prints
# each run's end-to-end wall time (a secure one includes making its CA and 11 identities) and its
# tick loop's (physics' progress.json: after the start gate), with real-time factors, and each
# variant's medians and their ratios to plain loopback. Asserts nothing about speed.
#   tests/bench/transport_bench.sh BUILD_BIN [SIMULATED_S] [REPEATS]
set -euo pipefail
bin=$(cd "$1" && pwd)
simulated_s=${2:-120}
repeats=${3:-3}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(dirname "$(dirname "$here")")
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$root/deploy/cyclonedds-loopback.xml}
# shellcheck source=../integration/netns_lib.sh
. "$root/tests/integration/netns_lib.sh"
work=$(mktemp -d)
trap 'netns_remove; rm -rf "$work"' EXIT
variants=(loopback loopback-secure)
if [ "$(id -u)" -eq 0 ] && ip netns list >/dev/null 2>&1; then
  netns_make "tb$$" 4 "$work/hosts.yaml"
  variants+=(namespaces namespaces-secure)
else
  echo "transport bench: not root, so loopback only"
fi
echo "transport bench: paper.yaml lockstep, run.duration_s=$simulated_s, $repeats x ${#variants[@]} runs, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
for i in $(seq "$repeats"); do
  for variant in "${variants[@]}"; do
    launch=("$bin/shoal")
    extra=()
    case $variant in namespaces*) launch=(ip netns exec "$netns_base" "$bin/shoal"); extra=(--hosts "$work/hosts.yaml") ;; esac
    case $variant in *-secure) extra+=(--secure) ;; esac
    out=$work/$variant-$i
    mkdir -p "$out"
    "${launch[@]}" run "$root/deploy/scenarios/paper.yaml" --mode lockstep --no-report --seed 1 \
      --set run.duration_s="$simulated_s" "${extra[@]}" --runs-dir "$out" >"$out.log" 2>&1 ||
      { tail -20 "$out.log" >&2; echo "transport bench: the $variant run $i failed" >&2; exit 1; }
  done
done
/usr/bin/python3 - "$work" "$repeats" "${variants[@]}" <<'PY'
import glob, json, os, statistics, sys
work, repeats, variants = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
runs = {v: [] for v in variants}
for v in variants:
    for i in range(1, repeats + 1):
        [folder] = glob.glob(os.path.join(work, f"{v}-{i}", "*", ""))
        manifest = json.load(open(os.path.join(folder, "manifest.json")))
        progress = json.load(open(os.path.join(folder, "progress.json")))
        run = {"wall": manifest["wall_time_s"], "loop": progress["wall_s"], "sim": progress["t"]}
        runs[v].append(run)
        print(f"{v} {i}: end to end {run['wall']:.2f} s ({run['sim'] / run['wall']:.1f}x), "
              f"tick loop {run['loop']:.2f} s ({run['sim'] / run['loop']:.1f}x)")
med = {v: {k: statistics.median(r[k] for r in rs) for k in ("wall", "loop")} for v, rs in runs.items()}
base = med["loopback"]
for v in variants:
    m = med[v]
    print(f"median {v}: end to end {m['wall']:.2f} s (ratio {m['wall'] / base['wall']:.3f}), "
          f"tick loop {m['loop']:.2f} s (ratio {m['loop'] / base['loop']:.3f})")
PY
