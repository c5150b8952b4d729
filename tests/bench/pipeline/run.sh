#!/usr/bin/env bash
# Pipeline benchmarks (run by tests/bench/run-all with the build dir as $1):
#  1. frame arrival -> hard task start latency (p50/p99/max), idle and with stress-ng loading the
#     other core (the RT executive runs on the last CPU);
#  2. CPU use of the whole subsystem (supervisor + every child) at 2 cameras x 20 fps 320x240,
#     no workload emulation — target < 5 % of one core;
#  3. the paper's experiment: monolithic/modular inter-activation jitter ratio (target >= 10;
#     REFLEX_BENCH_PIPELINE_EXPERIMENT=0 leaves it out).
# Results: <build>/bench-results/pipeline.json and a table on stdout.
set -euo pipefail
edir=
build=${1:-build/release}
top=$(cd "$(dirname "$0")/../../.." && pwd)
bin=$build/bin/reflex-vision
[[ -x $bin ]] || { echo "pipeline bench: $bin not built" >&2; exit 1; }
build=$(cd "$build" && pwd)
out=$build/bench-results
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$top"
secs=${REFLEX_BENCH_SECONDS:-10}
other=0   # the RT executive takes the last CPU; stress the other one

latency() {  # trace -> "p50 p99 max" of start - release (ms) for hard tasks
  /usr/bin/python3 - "$1" <<'PY'
import sys
lat = []
procs = []
for line in open(sys.argv[1]):
    f = line.split()
    if f and f[0] == "process": procs.append(f[-1] == "hard")
for line in open(sys.argv[1]):
    f = line.split()
    if f and f[0] == "a" and procs[int(f[1])]:
        lat.append((int(f[3]) - int(f[2])) / 1e6)
lat.sort()
def q(p): return lat[min(len(lat) - 1, int(p * len(lat)))] if lat else 0
print("%.3f %.3f %.3f %d" % (q(0.5), q(0.99), lat[-1] if lat else 0, len(lat)))
PY
}

cpu_of_tree() {  # pid -> utime+stime (s) of it and its children, from /proc
  /usr/bin/python3 - "$1" <<'PY'
import os, sys
root = int(sys.argv[1]); hz = os.sysconf("SC_CLK_TCK"); total = 0
for d in os.listdir("/proc"):
    if not d.isdigit(): continue
    try: f = open("/proc/%s/stat" % d).read().rsplit(")", 1)[1].split()
    except OSError: continue
    if int(d) == root or int(f[1]) == root: total += int(f[11]) + int(f[12])
print("%.3f" % (total / hz))
PY
}

echo "== pipeline: CPU of a whole ${secs} s run, start-up included =="
# wait4() on the supervisor: its own and its (reaped) children's user+sys time.
whole=$(/usr/bin/python3 - "$bin" "$secs" <<'PY'
import os, sys, time, subprocess
t0 = time.time()
p = subprocess.Popen([sys.argv[1], "--config", "config/robot.yaml", "--instance", "bench-pipe", "--duration", sys.argv[2],
                      "--quiet", "--json"], stdout=subprocess.DEVNULL)
_, _, ru = os.wait4(p.pid, 0)
print("%.2f %.1f" % (100 * (ru.ru_utime + ru.ru_stime) / (time.time() - t0), time.time() - t0))
PY
)
read -r whole_cpu whole_wall <<<"$whole"
echo "CPU use, whole run incl. start-up (${whole_wall} s wall): ${whole_cpu} % of one core"

steady_cpu() {  # config trace instance -> % of one core of the whole tree, after the start-up
  "$bin" --config "$1" --instance "$3" --duration "$((secs + 4))" --trace "$2" --quiet >/dev/null &
  local vpid=$! c0 c1 t0 t1
  sleep 3   # start-up (the supervisor loads the assets once; children fork) is not steady state
  c0=$(cpu_of_tree "$vpid"); t0=$(date +%s.%N)
  sleep "$((secs - 2))"
  c1=$(cpu_of_tree "$vpid"); t1=$(date +%s.%N)
  wait "$vpid"
  awk -v a="$c0" -v b="$c1" -v s="$t0" -v e="$t1" 'BEGIN { printf "%.2f", 100 * (b - a) / (e - s) }'
}

echo "== pipeline: idle run (${secs} s + start-up), synthetic cameras =="
synth_cpu=$(steady_cpu config/robot.yaml "$work/idle.trace" bench-pipe)
read -r p50 p99 max n <<<"$(latency "$work/idle.trace")"
echo "frame arrival -> hard start, idle:   p50 ${p50} ms  p99 ${p99} ms  max ${max} ms  (${n} activations)"
echo "CPU use with the synthetic field rendered live (every camera effect on): ${synth_cpu} % of one core"

# The robot's figure: the cameras replayed from a recording of that field, so a capture process
# does what it does with V4L2 (frames arrive, are copied into the pool and published) and the
# simulator's rendering (a test double for the camera, ~5 ms a frame) is not counted.
echo "== pipeline: idle run, cameras replayed from a recording of the same field =="
"$bin" --config config/robot.yaml --instance bench-rec --frames 40 --record "$work/rec" --quiet >/dev/null
printf 'base: %s/config/robot.yaml\ncameras:\n  front: {source: raw, path: %s, loop: true}\n  omni: {source: raw, path: %s, loop: true}\n' \
  "$top" "$work/rec" "$work/rec" >"$work/replay.yaml"
cpu=$(steady_cpu "$work/replay.yaml" "$work/replay.trace" bench-pipe)
echo "CPU use, whole subsystem, 2 x 20 fps 320x240, no emulation: ${cpu} % of one core (target < 5 %)"

sp50=0 sp99=0 smax=0 sn=0
if command -v stress-ng >/dev/null; then
  echo "== pipeline: with stress-ng --cpu 1 --vm 1 on CPU ${other} =="
  stress-ng --cpu 1 --vm 1 --vm-bytes 64M --taskset "$other" --timeout "$((secs + 5))s" --quiet &
  spid=$!
  sleep 1
  "$bin" --config config/robot.yaml --instance bench-pipe --duration "$secs" --trace "$work/stress.trace" --quiet >/dev/null
  kill "$spid" 2>/dev/null || true
  wait "$spid" 2>/dev/null || true
  read -r sp50 sp99 smax sn <<<"$(latency "$work/stress.trace")"
  echo "frame arrival -> hard start, stress: p50 ${sp50} ms  p99 ${sp99} ms  max ${smax} ms  (${sn} activations)"
fi

ratio=null
if [[ ${REFLEX_BENCH_PIPELINE_EXPERIMENT:-1} != 0 ]]; then
echo "== pipeline: the paper's experiment (monolithic then modular) =="
"$bin" --config config/robot.yaml --experiment paper >"$work/experiment.txt" 2>"$work/experiment.err" || {
  cat "$work/experiment.err" >&2; exit 1; }
edir=$(sed -n 's/^results in \(.*\)\/ (.*/\1/p' "$work/experiment.txt")
ratio=$(/usr/bin/python3 -c "import json,sys; print('%.1f' % json.load(open(sys.argv[1]))['comparison']['jitter_ratio'])" "$edir/summary.json")
sed -n '/^Monolithic vs modular/,$p' "$work/experiment.txt"
fi
cat >"$out/pipeline.json" <<JSON
{"idle": {"p50_ms": $p50, "p99_ms": $p99, "max_ms": $max, "n": $n},
 "stress": {"p50_ms": $sp50, "p99_ms": $sp99, "max_ms": $smax, "n": $sn},
 "cpu_percent_one_core": $cpu,
 "cpu_percent_one_core_synthetic_rendering": $synth_cpu,
 "cpu_percent_whole_run_with_startup": $whole_cpu,
 "experiment_jitter_ratio": $ratio}
JSON
echo "pipeline bench: results in $out/pipeline.json (experiment: ${edir:-not run})"
