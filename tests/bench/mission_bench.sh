#!/usr/bin/env bash
# Benchmark: the paper scenario end to end (issue 6, "Benchmark"). Runs it for SIMULATED_S
# simulated seconds in `inprocess` on one core (taskset -c 0) and in `lockstep` (every process
# over DDS, both cores), and prints the real-time factor of each, the lockstep overhead per
# tick over inprocess, the CPU time per tick, and the peak RSS of every process. Asserts
# nothing about speed or memory (docs/performance.md); fails only when a run does not finish.
#   tests/bench/mission_bench.sh BUILD_BIN [SIMULATED_S]
#
# Peak RSS, two readings per process: `max_rss_kb` from launcher.json (the supervisor's wait4
# ru_maxrss, which Linux floors at the supervisor's own peak when it spawned the process; see
# launcher_state.hpp) and VmHWM of /proc/<pid>/status sampled here every 0.2 s while the
# process runs (its own peak, less whatever it reached in its last 0.2 s).
set -euo pipefail
bin=$(cd "$1" && pwd)
simulated_s=${2:-120}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(dirname "$(dirname "$here")")
scenario=$root/deploy/scenarios/paper.yaml
export CYCLONEDDS_URI=${CYCLONEDDS_URI:-file://$root/deploy/cyclonedds-loopback.xml}
work=$(mktemp -d)
sampler=
trap '[ -z "$sampler" ] || kill "$sampler" 2>/dev/null || true; [ -n "${SHOAL_BENCH_KEEP:-}" ] || rm -rf "$work"' EXIT

echo "mission bench: $scenario, run.duration_s=$simulated_s, $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"

# sample_processes RUNS_DIR PID OUT: until killed, every 0.2 s, VmHWM and CPU time (user +
# system, clock ticks) of PID (`shoal` itself: the inprocess engine, or the supervisor) and,
# once a launcher.json under RUNS_DIR says "running", of each of its instances; the last
# reading per name goes to OUT ("name kB ticks" lines). Bash builtins only in the loop, so the
# sampling costs the benchmark next to nothing. Ends by itself once PID or this script is gone.
sample_processes() {
  local runs=$1 out=$3
  local -a names=(shoal) pids=("$2") stat
  local -A hwm=() cpu=()
  local listed= state name pid key value i
  while kill -0 "$2" 2>/dev/null && kill -0 $$ 2>/dev/null; do
    if [ -z "$listed" ]; then
      for state in "$runs"/*/launcher.json; do
        [ -e "$state" ] && grep -q '"phase": "running"' "$state" || continue
        while read -r name pid; do names+=("$name"); pids+=("$pid"); done < <(python3 - "$state" <<'PY'
import json, sys
for instance in json.load(open(sys.argv[1]))["instances"]:
    print(instance["name"], instance["pid"])
PY
)
        listed=1
      done
    fi
    for i in "${!pids[@]}"; do
      { while read -r key value _; do
          [ "$key" = VmHWM: ] && hwm[${names[$i]}]=$value
        done <"/proc/${pids[$i]}/status"; } 2>/dev/null || true
      # fields 14 and 15 of /proc/<pid>/stat (the command names here have no spaces)
      { read -r -a stat <"/proc/${pids[$i]}/stat" && cpu[${names[$i]}]=$((stat[13] + stat[14])); } 2>/dev/null || true
    done
    for name in "${!hwm[@]}"; do echo "$name ${hwm[$name]} ${cpu[$name]:-0}"; done >"$out"
    sleep 0.2
  done
}

# run_mission MODE [PREFIX...]: `shoal run` of the scenario in MODE under $work/MODE, sampled
# while it runs; prints the run folder. `times` before and after gives the CPU time of `shoal`
# and every process it waited for (the whole mission); the sampler is not yet reaped then.
run_mission() {
  local mode=$1
  shift
  mkdir -p "$work/$mode"
  times >"$work/$mode.times0"
  "$@" "$bin/shoal" run "$scenario" --mode "$mode" --set "run.duration_s=$simulated_s" \
    --runs-dir "$work/$mode" --no-report >"$work/$mode.out" 2>"$work/$mode.err" &
  local run=$!
  sample_processes "$work/$mode" "$run" "$work/$mode.samples" &
  sampler=$!
  local status=0
  wait "$run" || status=$?
  times >"$work/$mode.times1"
  kill "$sampler" 2>/dev/null || true
  wait "$sampler" 2>/dev/null || true
  sampler=
  if [ "$status" -ne 0 ]; then
    echo "the $mode run failed (exit $status):" >&2
    tail -n 20 "$work/$mode.err" >&2
    exit 1
  fi
  sed -n 's/^run: //p' "$work/$mode.out"  # --no-report: stdout names the run folder
}

inprocess_dir=$(run_mission inprocess taskset -c 0)
lockstep_dir=$(run_mission lockstep)

python3 - "$inprocess_dir" "$lockstep_dir" "$work/inprocess.samples" "$work/lockstep.samples" "$(getconf CLK_TCK)" <<'EOF'
import json, pathlib, sys

AGENT_LIMIT_KB = 30e6 / 1024  # 30 MB = 30,000,000 bytes = 29,297 KiB (ru_maxrss and VmHWM are KiB)

def load(path):
    p = pathlib.Path(path)
    return json.loads(p.read_text()) if p.exists() else {}

def children_cpu_s(times_file):  # the second line of bash's `times`: children's user and sys
    user, system = pathlib.Path(times_file).read_text().splitlines()[1].split()
    seconds = lambda text: float(text[:text.index("m")]) * 60 + float(text[text.index("m") + 1:-1])
    return seconds(user) + seconds(system)

def samples(path):  # name -> (VmHWM kB, CPU s)
    p = pathlib.Path(path)
    lines = p.read_text().splitlines() if p.exists() else []
    return {name: (int(kb), int(ticks) / int(sys.argv[5])) for name, kb, ticks in (line.split() for line in lines if line.strip())}

runs = {}
for mode, run_dir, note in (("inprocess", sys.argv[1], "taskset -c 0"), ("lockstep", sys.argv[2], "2 cores")):
    d = pathlib.Path(run_dir)
    manifest, progress = load(d / "manifest.json"), load(d / "progress.json")
    if not manifest.get("completed"):
        sys.exit(f"{mode}: the run did not complete ({d})")
    work = pathlib.Path(sys.argv[3]).parent
    cpu_s = children_cpu_s(work / f"{mode}.times1") - children_cpu_s(work / f"{mode}.times0")
    run = dict(ticks=progress["last_k"] + 1, sim=manifest["simulated_s"], wall=manifest["wall_time_s"],
               loop=progress["wall_s"], cpu=cpu_s)  # loop: the clock owner's tick loop (lockstep: after the start gate)
    runs[mode] = run
    print(f"{mode} ({note}): {run['sim']:.1f} s simulated, {run['ticks']} ticks; end to end {run['wall']:.2f} s "
          f"wall = {run['sim'] / run['wall']:.1f}x real time; tick loop {run['loop']:.2f} s = "
          f"{progress['t'] / run['loop']:.1f}x; CPU of all its processes {cpu_s:.2f} s = "
          f"{cpu_s / run['ticks'] * 1e6:.0f} us per tick")

inp, lock = runs["inprocess"], runs["lockstep"]
print(f"lockstep overhead per tick over inprocess: end to end {(lock['wall'] - inp['wall']) / lock['ticks'] * 1e6:.0f} us, "
      f"tick loop {(lock['loop'] - inp['loop']) / lock['ticks'] * 1e6:.0f} us "
      f"(lockstep outside its tick loop: {lock['wall'] - lock['loop']:.2f} s of start-up, start gate and teardown)")

print(f"inprocess peak RSS: VmHWM sampled {samples(sys.argv[3]).get('shoal', (None,))[0]} kB")
state = load(pathlib.Path(sys.argv[2]) / "launcher.json")
floor = state.get("supervisor", {}).get("max_rss_kb", 0)
sampled = samples(sys.argv[4])
own_hwm = lambda name: sampled.get(name, (None, 0))[0]
own_cpu_us = lambda name: sampled.get(name, (None, 0))[1] / lock["ticks"] * 1e6
print(f"lockstep peak RSS [kB] and CPU per tick (sampled; the last 0.2 s uncounted): launcher (shoal, the "
      f"supervisor) max_rss_kb {floor}, VmHWM {own_hwm('shoal')}, CPU {own_cpu_us('shoal'):.0f} us")
worst_agent = 0
for instance in state.get("instances", []):
    name, rss, own = instance["name"], instance.get("max_rss_kb"), own_hwm(instance["name"])
    note = "   (max_rss_kb not above the supervisor's peak: an upper bound only)" if rss is not None and rss <= floor else ""
    print(f"  {name:8s} max_rss_kb {rss}, VmHWM {own}, CPU {own_cpu_us(name):.0f} us{note}")
    if name not in ("physics", "comms"):  # the agents: the ROSV and the vehicles
        worst_agent = max(worst_agent, own or 0, rss if rss is not None and rss > floor else 0)

for mode, target in (("inprocess", 40), ("lockstep", 20)):
    factor = runs[mode]["sim"] / runs[mode]["wall"]
    print(f"target {mode} >= {target}x real time: {'met' if factor >= target else 'NOT met'} ({factor:.1f}x end to end)")
print(f"target every agent < 30 MB RSS: {'met' if worst_agent < AGENT_LIMIT_KB else 'NOT met'} "
      f"(largest agent {worst_agent} kB of {AGENT_LIMIT_KB:.0f})")
EOF
