#!/usr/bin/env bash
# The report and the plot scripts run under Debian's python3 whatever Python the caller lives in
# (issue 15, "The report"), a closed output pipe does not kill `shoal run`, and a run folder
# without its scenario.yaml is refused instead of judged against built-in defaults.
#   1. `shoal run` (2 s, inprocess) from a hostile Python environment — a fake `python3` first
#      in PATH, PYTHONHOME, PYTHONPATH and VIRTUAL_ENV pointing nowhere — with stdout and stderr
#      into `head -1`: the launcher exits 0 (not 141, SIGPIPE), and metrics.json and report.md
#      are written.
#   2. `shoal report` of that folder with its plots, and deploy/plot_potentials.py, in the same
#      environment: both succeed and draw their PNGs.
#   3. Without scenario.yaml, `shoal report` exits 2 naming it and leaves metrics.json alone.
# Usage: report_isolation.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"
scenario=$src/deploy/scenarios/paper.yaml

# A python3 that fails loudly: whoever finds Python through PATH gets it.
mkdir -p "$work/fake"
printf '#!/bin/sh\necho "fake python3 from PATH: $*" >&2\nexit 3\n' >"$work/fake/python3"
chmod +x "$work/fake/python3"
hostile=(env "PATH=$work/fake:$PATH" PYTHONHOME=/nonexistent PYTHONPATH=/nonexistent/site
         VIRTUAL_ENV=/nonexistent/venv)
"${hostile[@]}" python3 -c 'pass' 2>/dev/null && fail "the fake python3 is not first in PATH"

# 1. A closed pipe and a hostile environment.
set +o pipefail
timeout -k 5 120 "${hostile[@]}" "$bin/shoal" run "$scenario" --mode inprocess --set run.duration_s=2 \
  --no-plots --runs-dir "$work/runs" 2>&1 | head -n 1 >"$work/first_line"
statuses=("${PIPESTATUS[@]}")
set -o pipefail
[ "${statuses[0]}" -eq 0 ] || fail "shoal run into a closed pipe: exit ${statuses[0]} (141 is SIGPIPE), expected 0"
run_dir=$(find_run_dir "$work/runs")
for f in metrics.json report.md; do
  [ -s "$run_dir/$f" ] || fail "the report under a hostile Python environment wrote no $f"
done
grep -Eq '"finished": *true' "$run_dir/manifest.json" || fail "the run folder was not marked finished"
echo "ok: shoal run survives a closed pipe (exit 0) and its report runs in a hostile Python environment"

# 2. The report with its plots, and the potential-field plot, in the same environment.
"${hostile[@]}" "$bin/shoal" report "$run_dir" >"$work/report.log" 2>&1 || { show_log "$work/report.log"; fail "shoal report failed"; }
[ -s "$run_dir/trajectories.png" ] || { show_log "$work/report.log"; fail "shoal report drew no trajectories.png"; }
"${hostile[@]}" "$src/deploy/plot_potentials.py" "$scenario" --grid 5 --bin "$bin" --out "$work/field.png" >"$work/field.log" 2>&1 ||
  { show_log "$work/field.log"; fail "deploy/plot_potentials.py failed"; }
[ -s "$work/field.png" ] || fail "deploy/plot_potentials.py drew nothing"
# Its output reads in a pipe or a log: no carriage returns (issue 17), and the path it drew.
! grep -q $'\r' "$work/field.log" || fail "deploy/plot_potentials.py writes carriage returns into piped output"
[ "$(tail -n1 "$work/field.log")" = "$work/field.png" ] || { show_log "$work/field.log"; fail "deploy/plot_potentials.py did not print its PNG's path last"; }
echo "ok: shoal report (with plots) and deploy/plot_potentials.py run in a hostile Python environment"

# 3. No scenario.yaml: refused, nothing rewritten.
rm "$run_dir/scenario.yaml"
before=$(md5sum <"$run_dir/metrics.json")
rc=0
"$bin/shoal" report "$run_dir" >"$work/noscenario.log" 2>&1 || rc=$?
[ "$rc" -eq 2 ] || { show_log "$work/noscenario.log"; fail "shoal report without scenario.yaml: exit $rc, expected 2"; }
grep -q "scenario.yaml is missing" "$work/noscenario.log" || { show_log "$work/noscenario.log"; fail "scenario.yaml not named"; }
[ "$(md5sum <"$run_dir/metrics.json")" = "$before" ] || fail "metrics.json was rewritten without scenario.yaml"
echo "ok: shoal report refuses a run folder without scenario.yaml (exit 2)"
