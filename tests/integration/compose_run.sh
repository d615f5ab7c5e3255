#!/usr/bin/env bash
# A compose file that runs (issue 16, docs/deploy.md "Containers"): `shoal compose` of a
# mission's manifest (the one `shoal run` wrote) passes `docker-compose config`, and its
# services' command lines and environments — the container entrypoints, which use the image's
# binaries by name and only paths mounted at their own place — run as they stand here, outside
# a container (this machine has no container engine), with this build's bin first on PATH:
# the swarm they make runs to its last tick with the records of `shoal run`.
# Usage: compose_run.sh BUILD/bin SOURCE_DIR
set -euo pipefail
bin=$1
src=$(cd "$2" && pwd)
# shellcheck source=mission_lib.sh
. "$src/tests/integration/mission_lib.sh"
command -v docker-compose >/dev/null || fail "docker-compose is missing (deploy/shoal setup installs it)"

run_mission reference 120 "$src/deploy/scenarios/paper.yaml" --mode lockstep --seed 1 --set run.duration_s=5 --no-report
[ "$run_rc" -eq 0 ] || { show_log "$work/reference.log"; fail "the reference run exited $run_rc"; }
reference=$run_dir

# A domain of the test's own, held (flock, as shoal's allocator does) while its swarm runs.
lock_dir=${SHOAL_DOMAIN_LOCK_DIR:-/tmp/shoal-domains}
mkdir -p "$lock_dir"
domain=""
for id in $(seq 232 -1 1); do
  exec {lock_fd}>"$lock_dir/domain-$id.lock"
  if flock -n "$lock_fd"; then domain=$id; break; fi
  exec {lock_fd}>&-
done
[ -n "$domain" ] || fail "no free domain id"

composed=$work/composed
mkdir -p "$composed"
"$bin/shoal" compose -f "$reference/mission.yaml" --run-dir "$composed" --domain "$domain" \
  -o "$composed/docker-compose.yml" 2>"$work/compose.log" || { cat "$work/compose.log" >&2; fail "shoal compose failed"; }
cat "$work/compose.log"
docker-compose -f "$composed/docker-compose.yml" config -q 2>"$work/config.log" ||
  { cat "$work/config.log" >&2; fail "docker-compose config refused the file"; }
echo "ok: docker-compose config accepts the file"

# Every service, started as its entrypoint says, in depends_on order.
/usr/bin/python3 - "$composed/docker-compose.yml" "$bin" "$reference" "$composed" <<'PY'
import os, subprocess, sys, time, yaml
compose_file, bin_dir, reference, composed = sys.argv[1:5]
services = yaml.safe_load(open(compose_file))["services"]
failures = []
for name, s in services.items():
    if s.get("image") != "shoal:bookworm" or s.get("build", {}).get("dockerfile") != "deploy/Dockerfile":
        failures.append(f"{name}: not the shoal:bookworm image of deploy/Dockerfile")
    if "/" in s["command"][0]:
        failures.append(f"{name}: command {s['command'][0]} is a host path, not the image's binary")
    for volume in s.get("volumes", []):
        host, inside = volume.split(":")[:2]
        if host != inside or not os.path.exists(host):
            failures.append(f"{name}: volume {volume} is not an existing path mounted at its own place")
    mounted = [v.split(":")[0] for v in s.get("volumes", [])]
    for word in s["command"] + list(s["environment"].values()):
        path = word[len("file://"):] if word.startswith("file://") else word
        if path.startswith("/") and not any(path == m or path.startswith(m + "/") for m in mounted):
            failures.append(f"{name}: {path} is not inside anything mounted")
if failures:
    sys.exit("FAIL: " + "; ".join(failures))
order, placed = [], set()
while len(order) < len(services):
    ready = [n for n, s in services.items() if n not in placed and set(s.get("depends_on", [])) <= placed]
    order.append(ready)
    placed.update(ready)
children = {}
for group in order:
    for name in group:
        s = services[name]
        env = dict(os.environ)
        # compose interpolates ${SHOAL_DOMAIN_ID:-N} and turns $$ into $; nothing else here has either.
        for key, value in s["environment"].items():
            value = str(value)
            if value.startswith("${SHOAL_DOMAIN_ID:-"):
                value = value[len("${SHOAL_DOMAIN_ID:-"):-1]
            env[key] = value.replace("$$", "$")
        env["PATH"] = bin_dir + ":" + env["PATH"]
        log = open(os.path.join(composed, f"{name}.out"), "w")
        children[name] = subprocess.Popen([w.replace("$$", "$") for w in s["command"]], env=env, stdout=log, stderr=log)
deadline = time.monotonic() + 120
codes = {}
for name, child in children.items():
    try:
        codes[name] = child.wait(timeout=max(1, deadline - time.monotonic()))
    except subprocess.TimeoutExpired:
        child.kill()
        codes[name] = "timeout"
print("entrypoints: " + ", ".join(f"{n} {c}" for n, c in codes.items()))
if any(c != 0 for c in codes.values()):
    for name in codes:
        if codes[name] != 0:
            sys.stderr.write(f"--- {name}.out\n" + open(os.path.join(composed, f"{name}.out")).read()[-2000:])
    sys.exit("FAIL: a service's entrypoint did not end with 0")
for table in ("truth.csv", "commands.csv", "estimates.csv", "comms.csv"):
    if open(os.path.join(reference, table), "rb").read() != open(os.path.join(composed, table), "rb").read():
        failures.append(f"{table} differs from shoal run's")
if failures:
    sys.exit("FAIL: " + "; ".join(failures))
print(f"ok: the {len(services)} entrypoints of the compose file ran the swarm with the records of shoal run")
PY
