#!/usr/bin/env bash
# Soak (issue 15): N back-to-back short lockstep runs of paper.yaml (10 simulated seconds
# each). After every run: no process of it left, its domain's lock free, no new shared-memory
# segment; and across the runs each process's own peak RSS (VmHWM, the last line of its log)
# stays flat. Prints one line per run and a summary; exits 1 on a leftover or a growing RSS.
# A scripted benchmark (docs/reliability.md, "Soak"), not a ctest: it takes about N x 3 s.
# Usage: soak.sh BUILD/bin [N=20]
set -euo pipefail
bin=$1
runs=${2:-20}
src=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$src/deploy/cyclonedds-loopback.xml}
lockdir=${SHOAL_DOMAIN_LOCK_DIR:-${TMPDIR:-/tmp}/shoal-domains}
work=$(mktemp -d "${TMPDIR:-/tmp}/shoal-soak.XXXXXX")
trap 'rm -rf "$work"' EXIT
shm_before=$(find /dev/shm -maxdepth 1 -mindepth 1 2>/dev/null | sort)
failures=0
printf '%4s %8s %10s %10s %10s %s\n' run wall_s physics_kB comms_kB v0_kB leftovers
for i in $(seq 1 "$runs"); do
  out="$work/run-$i"
  t0=$(date +%s.%N)
  "$bin/shoal" run "$src/deploy/scenarios/paper.yaml" --mode lockstep --no-report --seed "$i" \
    --set run.duration_s=10 --runs-dir "$out" >"$work/run-$i.log" 2>&1 || { tail -20 "$work/run-$i.log"; exit 1; }
  t1=$(date +%s.%N)
  dir=$(find "$out" -mindepth 1 -maxdepth 1 -type d)
  domain=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["domain_id"])' "$dir/manifest.json")
  peak() { grep -h "peak RSS" "$dir/logs/$1.log" | tail -n 1 | grep -oE '[0-9]+ kB' | cut -d' ' -f1; }
  left=$(pgrep -f -- "$out" || true)
  flock -n "$lockdir/domain-$domain.lock" true || left="$left domain-$domain-locked"
  printf '%4d %8.2f %10s %10s %10s %s\n' "$i" "$(echo "$t1 - $t0" | bc)" "$(peak physics)" "$(peak comms)" "$(peak v0)" "${left:-none}"
  [ -z "$left" ] || failures=$((failures + 1))
  echo "$(peak physics) $(peak comms) $(peak v0)" >>"$work/rss"
done
shm_after=$(find /dev/shm -maxdepth 1 -mindepth 1 2>/dev/null | sort)
[ "$shm_before" = "$shm_after" ] || { echo "new shared-memory segments: $(comm -13 <(echo "$shm_before") <(echo "$shm_after"))"; failures=$((failures + 1)); }
/usr/bin/python3 - "$work/rss" <<'PY' || failures=$((failures + 1))
import sys
rows = [list(map(int, l.split())) for l in open(sys.argv[1]) if l.strip()]
names = ("physics", "comms", "v0")
bad = []
for j, name in enumerate(names):
    col = [r[j] for r in rows]
    # the first runs warm caches; growth is judged from the third run on
    base, last = col[min(2, len(col) - 1)], col[-1]
    print(f"{name}: peak RSS {min(col)}..{max(col)} kB over {len(col)} runs (run 3 {base} kB, last {last} kB)")
    if last > base * 1.05 + 512:
        bad.append(name)
if bad:
    sys.exit(f"RSS grew: {', '.join(bad)}")
PY
[ "$failures" -eq 0 ] && echo "soak: $runs runs, nothing left behind, RSS flat" || { echo "soak: $failures problem(s)"; exit 1; }
