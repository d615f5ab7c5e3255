#!/usr/bin/env bash
# `shoal run --domain N` (issue 17, "Live observers"; docs/topics.md): a client that joins the
# domain first sees the run from its first tick, and the domain is held like an allocated one —
# a second run asking for it while the first runs is refused (exit 2) before it makes anything.
# Usage: mission_domain.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$(cd "$2" && pwd)
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"

# A free domain, found the allocator's way (its lock files); the highest free, away from the
# lowest ids that allocate_domain() hands to the other tests' runs.
lock_dir=${SHOAL_DOMAIN_LOCK_DIR:-/tmp/shoal-domains}
mkdir -p "$lock_dir"
domain=
for n in $(seq 232 -1 150); do
  if flock -n "$lock_dir/domain-$n.lock" true 2>/dev/null; then domain=$n; break; fi
done
[ -n "$domain" ] || fail "no free DDS domain id from 150 to 232"

timeout -k 5 120 "$bin/shoal-monitor-example" --domain "$domain" --timeout-s 100 >"$work/monitor.out" 2>"$work/monitor.err" &
monitor=$!
sleep 1  # its participant and reader exist before the run does

mkdir -p "$work/first" "$work/second"
timeout -k 10 120 "$bin/shoal" run "$src/deploy/scenarios/paper.yaml" --mode lockstep --no-report --seed 1 \
  --set run.duration_s=20 --domain "$domain" --runs-dir "$work/first" >"$work/first.out" 2>"$work/first.log" &
first=$!
# Once its launcher runs on the domain (launcher.json says so).
first_domain=$(domain_of "$work/first") || { show_log "$work/first.log"; fail "the first run never started"; }
[ "$first_domain" = "$domain" ] || fail "the first run is on domain $first_domain, not $domain"
first_dir=$(find_run_dir "$work/first")

# While it runs: the same domain again.
second_rc=0
timeout -k 5 60 "$bin/shoal" run "$src/deploy/scenarios/paper.yaml" --mode lockstep --no-report --seed 1 \
  --set run.duration_s=20 --domain "$domain" --runs-dir "$work/second" >"$work/second.out" 2>&1 || second_rc=$?
[ "$second_rc" -eq 2 ] || { cat "$work/second.out" >&2; fail "a second run on domain $domain exited $second_rc, expected 2"; }
grep -q -- "--domain: DDS domain id $domain is in use" "$work/second.out" ||
  { cat "$work/second.out" >&2; fail "the refusal does not say the domain is in use"; }
[ -z "$(ls -A "$work/second")" ] || fail "the refused run made $(ls "$work/second")"
echo "ok: a second run on domain $domain: exit 2, $(head -n1 "$work/second.out")"

first_rc=0
wait "$first" || first_rc=$?
[ "$first_rc" -eq 0 ] || { show_log "$work/first.log"; fail "the run on domain $domain exited $first_rc"; }
grep -q "\"domain_id\": *$domain" "$first_dir/manifest.json" || fail "manifest.json does not give domain $domain"
[ "$(cat "$work/first.out")" = "run: $first_dir" ] || fail "--no-report: stdout is '$(cat "$work/first.out")', not 'run: <the run folder>'"
# The monitoring publication is best-effort keep-last-1 (docs/topics.md): a sample can be
# replaced before a busy reader takes it, the last one included, so the client may still be
# waiting for it: it gets 5 s, then is stopped.
for _ in $(seq 1 50); do kill -0 "$monitor" 2>/dev/null || break; sleep 0.1; done
kill "$monitor" 2>/dev/null || true
wait "$monitor" 2>/dev/null || true
first_k=$(awk 'NR == 1 { print $1 }' "$work/monitor.out")
last_k=$(awk 'END { print $1 }' "$work/monitor.out")
samples=$(wc -l <"$work/monitor.out")
echo "monitor on domain $domain from before the run: $samples samples, ticks $first_k..$last_k"
# Joined before tick 0: its first sample is one of the first ticks (0 unless replaced unread).
[ -n "$first_k" ] && [ "$first_k" -le 10 ] || fail "the client that joined first saw tick '$first_k' first, not one of ticks 0..10"
[ -n "$last_k" ] && [ "$last_k" -ge 990 ] || fail "the client's last sample is tick '$last_k', not near the run's last (1000)"
echo "ok: shoal run --domain $domain: a client that joined first saw ticks $first_k..$last_k"

# The launcher's own output around a run with its report (issue 17, frictions 1 and 3): progress
# lines with an ETA, the report step announced, report.md's path once on stdout, set-up, run and
# report timed apart in manifest.json, and the report `shoal run` wrote equal to the one
# `shoal report` writes again from the folder.
mkdir -p "$work/reported"
"$bin/shoal" run "$src/deploy/scenarios/paper.yaml" --mode inprocess --seed 1 --set run.duration_s=30 \
  --runs-dir "$work/reported" >"$work/reported.out" 2>"$work/reported.log" ||
  { show_log "$work/reported.log"; fail "the reported run failed"; }
reported=$(find_run_dir "$work/reported")
[ "$(cat "$work/reported.out")" = "report: $reported/report.md" ] ||
  fail "stdout of a run with its report is '$(cat "$work/reported.out")', not report.md's path once"
grep -q "ETA [0-9]" "$work/reported.log" || { cat "$work/reported.log" >&2; fail "no progress line gives an ETA"; }
grep -q "shoal: writing the report" "$work/reported.log" || fail "the report step is not announced"
/usr/bin/python3 - "$reported/manifest.json" <<'PY' || fail "manifest.json does not time set-up, run and report apart"
import json, sys
m = json.load(open(sys.argv[1]))
keys = ("setup_wall_s", "wall_time_s", "report_wall_s", "total_wall_s")
assert all(isinstance(m.get(k), (int, float)) and m[k] >= 0 for k in keys), {k: m.get(k) for k in keys}
assert m["total_wall_s"] >= m["setup_wall_s"] + m["wall_time_s"] + m["report_wall_s"] - 0.01, m
print("manifest: " + ", ".join(f"{k} {m[k]:.2f}" for k in keys))
PY
cp "$reported/report.md" "$work/report-by-run.md"
"$bin/shoal" report "$reported" >"$work/report-again.out" 2>&1 || { cat "$work/report-again.out" >&2; fail "shoal report failed"; }
diff "$work/report-by-run.md" "$reported/report.md" >"$work/report.diff" ||
  { cat "$work/report.diff" >&2; fail "the report shoal run wrote differs from shoal report's"; }
echo "ok: progress with an ETA, the report announced, its path once, times apart, and one report either way"
