#!/usr/bin/env bash
# run_fuzz.sh <target binary> <work dir> <runs|replay> <seed dir> <regressions dir> [more seed dirs]
# One bounded fuzz run (tests/fuzz/README.md):
#   <runs>  libFuzzer, seed 1, that many inputs after the corpus; new inputs go to
#           <work dir>/corpus (never into the source tree), a crash to <work dir>/crash-*;
#   replay  the driver of a build without libFuzzer: each seed and regression once.
# Exit 0 when every input held every property; otherwise the target's own status, with the
# saved input named and how to keep it as a regression.
set -euo pipefail
target=$1 work=$2 runs=$3 seeds=$4 regressions=$5
shift 5
inputs=("$seeds")
[ -d "$regressions" ] && inputs+=("$regressions")
inputs+=("$@")
mkdir -p "$work"
if [ "$runs" = replay ]; then
  exec "$target" "${inputs[@]}"
fi
rm -rf "$work/corpus" "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-*
mkdir -p "$work/corpus"
status=0
"$target" -seed=1 -runs="$runs" -max_total_time=300 -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 -artifact_prefix="$work/" "$work/corpus" "${inputs[@]}" || status=$?
if [ "$status" -ne 0 ]; then
  for artifact in "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-*; do
    [ -e "$artifact" ] || continue
    echo "run_fuzz: input saved as $artifact; once fixed, keep it:" >&2
    echo "run_fuzz:   cp $artifact $regressions/" >&2
  done
fi
exit "$status"
