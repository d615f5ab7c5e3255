"""One inprocess `shoal run` for the studies (parameter_study.py, benchmark.py): its metrics.json
read back, its bulky CSV records deleted unless asked to keep some (a run folder keeps
scenario.yaml, manifest.json, metrics.json and report.md)."""
import json
import os
import subprocess

RECORDS = ("truth.csv", "commands.csv", "estimates.csv", "contacts.csv", "faults.csv", "comms.csv")


def run_one(shoal, scenario, runs_dir, sets, seed, keep=()):
    """Returns the run's metrics with `run_dir`, or {"failure": ...} when it left none."""
    cmd = [shoal, "run", scenario, "--mode", "inprocess", "--seed", str(seed), "--runs-dir", runs_dir, "--no-plots"]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    run_dir = None
    for line in p.stdout.splitlines():
        if line.startswith("report: "):
            run_dir = os.path.dirname(line[len("report: "):].strip())
    if run_dir is None or not os.path.exists(os.path.join(run_dir, "metrics.json")):
        return {"failure": f"shoal run exited {p.returncode}: {p.stderr.strip()[-300:]}"}
    with open(os.path.join(run_dir, "metrics.json")) as f:
        m = json.load(f)
    for name in RECORDS:
        if name in keep:
            continue
        try:
            os.remove(os.path.join(run_dir, name))
        except FileNotFoundError:
            pass
    m["run_dir"] = run_dir
    return m
