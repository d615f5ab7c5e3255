#!/usr/bin/env bash
# `shoal tune` end to end on a tiny campaign (issue 12, "What it must show"): the paper
# scenario with its obstacle moved to 5 m along the track and 70 s runs (the object passes it
# at ~65 s), 8 design vectors, 2 test runs, 2 verification candidates, a direct-NLopt budget
# of 2. One tuning runs uninterrupted; a second is killed by SIGKILL once its campaign has
# three rows, leaves no run behind, and resumes with the same command to the same
# dataset.csv, no run done twice. The model reloads in `shoal-tuner predict`.
# Usage: tune_campaign.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"

tune=("$bin/shoal" tune "$src/deploy/scenarios/paper.yaml" --tuning-dir "$work/tuning"
  --duration 70 --set "obstacles.0.center_m=[5,1.85,11.3]"
  --design-size 8 --test-runs 2 --verification-candidates 2 --verification-seeds 1 --direct-budget 2
  --jobs 2 --threads 2 --hidden 6,9 --restarts 2 --max-epochs 300 --patience 40 --sobol-samples 512)

t0=$(date +%s)
timeout -k 5 120 "${tune[@]}" --id reference >"$work/reference.log" 2>&1 || { show_log "$work/reference.log"; fail "the reference tuning failed"; }
echo "reference tuning: $(( $(date +%s) - t0 )) s"
ref=$work/tuning/reference

# The killed one: SIGKILL once dataset.csv has three rows.
timeout -k 5 120 "${tune[@]}" --id killed >"$work/killed.log" 2>&1 &
pid=$!
killed=$work/tuning/killed
for _ in $(seq 600); do
  rows=0
  [ -f "$killed/dataset.csv" ] && rows=$(( $(wc -l <"$killed/dataset.csv") - 1 ))
  [ "$rows" -ge 3 ] && break
  sleep 0.05
done
[ "$rows" -ge 3 ] || fail "the killed tuning never got three rows"
pkill -KILL -P "$pid" shoal 2>/dev/null || true   # timeout's child: shoal tune
kill -KILL "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
rows_at_kill=$(( $(wc -l <"$killed/dataset.csv") - 1 ))
[ "$rows_at_kill" -lt 8 ] || fail "the campaign finished before the kill"
cp "$killed/runs/dataset.log" "$work/log_at_kill"
sleep 0.5
left=$(pgrep -f -- "$killed/runs" || true)
[ -z "$left" ] || fail "runs outlived the killed tuning: $left"
echo "killed after $rows_at_kill rows; no run left behind"

timeout -k 5 120 "${tune[@]}" --id killed >"$work/resumed.log" 2>&1 || { show_log "$work/resumed.log"; fail "the resumed tuning failed"; }
cmp "$ref/dataset.csv" "$killed/dataset.csv" || fail "the resumed dataset.csv differs from the uninterrupted one"
cmp "$ref/design.csv" "$killed/design.csv" || fail "design.csv differs"

/usr/bin/python3 - "$ref" "$killed" "$work/log_at_kill" <<'PY'
import csv, json, sys
ref, killed, log_at_kill = sys.argv[1:]
done_at_kill = set()
with open(f"{killed}/dataset.csv") as f:
    pass
before = open(log_at_kill).read()
after = open(f"{killed}/runs/dataset.log").read()[len(before):]
rows_before = [l.split() for l in before.splitlines() if l.startswith("done ")]
done = {int(w[1]) for w in rows_before}
restarted = [int(l.split()[1]) for l in after.splitlines() if l.startswith("start ")]
twice = sorted(done & set(restarted))
assert not twice, f"runs done twice: {twice}"
assert len(set(restarted)) + len(done) == 8, (restarted, done)
s = json.load(open(f"{ref}/summary.json"))
for key in ("test_mae_m", "test_error_variance", "grid_search_s", "p_opt", "delta_opt_predicted_m",
            "delta_opt_simulated_m", "hidden_units", "epochs", "l_range_m"):
    assert key in s, f"summary.json has no {key}"
k = json.load(open(f"{killed}/summary.json"))
assert s["p_opt"] == k["p_opt"] and s["hidden_units"] == k["hidden_units"], "the resumed tuning chose another optimum"
print(f"ok: {len(done)} runs kept, {len(restarted)} run after the kill, none twice; "
      f"P_opt {list(s['p_opt'].values())}, predicted delta {s['delta_opt_predicted_m']:.3f} m, "
      f"simulated {s['delta_opt_simulated_m']}, test MAE {s['test_mae_m']}, l range {s['l_range_m']}")
print(json.dumps(s["p_opt"]), file=open(f"{ref}/p_opt.json", "w"))
PY
predicted=$("$bin/shoal-tuner" predict --model "$ref/model.json" <"$ref/p_opt.json")
/usr/bin/python3 - "$ref" "$predicted" <<'PY'
import json, sys
s = json.load(open(f"{sys.argv[1]}/summary.json"))
l = json.loads(sys.argv[2])["l_m"]
assert abs(l - s["l_opt_predicted_m"]) < 1e-9, (l, s["l_opt_predicted_m"])
print(f"ok: model.json reloads: predict gives l = {l:.6f} m at P_opt, as the search did")
PY
for f in report.md model.json summary.json fit.png training_curve.png sensitivity.png delta_map.png verification.csv test.csv direct.csv; do
  [ -s "$ref/$f" ] || fail "no $f in the tuning folder"
done
echo "ok: tune_campaign"
