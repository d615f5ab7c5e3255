#!/usr/bin/env bash
# Benchmark (issue 14): runs per hour of the paper scenario on this machine's cores, through
# `shoal sweep` with the local engine and through a single-node Slurm started here (the
# slurm_lib.sh of the integration tests), both in one call so their ratio is not the machine's
# day. One grid point × RUNS seeds of SIMULATED_S simulated seconds each (inprocess, with the
# runs' metrics and reports, no plots), --jobs = the cores. Prints the figures; asserts nothing.
#   tests/bench/sweep_bench.sh BUILD_BIN [RUNS] [SIMULATED_S]
set -euo pipefail
bin=$(cd "$1" && pwd)
runs=${2:-4}
simulated_s=${3:-420}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(dirname "$(dirname "$here")")
# shellcheck source=../integration/slurm_lib.sh
. "$root/tests/integration/slurm_lib.sh"
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$root/deploy/cyclonedds-loopback.xml}
work=$(mktemp -d)
trap 'slurm_stop "$work/slurm"; rm -rf "$work"' EXIT
cores=$(nproc)
echo "sweep bench: paper.yaml, $runs runs of $simulated_s s, $cores cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"

sweep() {  # ENGINE: prints the wall time in seconds
  local engine=$1 t0 t1
  t0=$(date +%s.%N)
  "$bin/shoal" sweep "$root/deploy/scenarios/paper.yaml" --seeds "$runs" --duration "$simulated_s" \
    --jobs "$cores" --engine "$engine" --sweeps-dir "$work/sweeps" --id "$engine" --no-plots >"$work/$engine.log" 2>&1 ||
    { tail -n 20 "$work/$engine.log" >&2; exit 1; }
  t1=$(date +%s.%N)
  awk "BEGIN { printf \"%.2f\", $t1 - $t0 }"
}

local_s=$(sweep local)
slurm_start "$work/slurm" >/dev/null || { echo "the single-node Slurm did not start" >&2; exit 1; }
slurm_s=$(sweep slurm)
slurm_stop "$work/slurm"
rate() { awk "BEGIN { printf \"%.0f\", $runs * 3600 / $1 }"; }
echo "local: $runs runs in $local_s s = $(rate "$local_s") runs/hour"
echo "slurm: $runs runs in $slurm_s s = $(rate "$slurm_s") runs/hour (single node, $cores task(s) at once)"
echo "slurm / local wall time: $(awk "BEGIN { printf \"%.2f\", $slurm_s / $local_s }")"
