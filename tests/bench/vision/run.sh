#!/usr/bin/env bash
# Vision benchmark ratios from one bench_vision run: our full ball search (ball absent) against the
# OpenCV pipeline (YUYV->BGR->HSV, inRange, connectedComponentsWithStats) at 320x240 and 640x480,
# with OpenCV on one thread and on its default thread count; and classification in pixels/ns.
# One-thread comparisons use CPU time (this machine is shared: wall time includes waiting for a
# core); OpenCV on its default thread count is compared by wall time (its worker threads' CPU time
# is not in the calling thread's), so those ratios carry the machine's load noise.
#   tests/bench/vision/run.sh BUILD_DIR
set -euo pipefail
build=${1:?usage: $0 BUILD_DIR}
out=$build/bench-results
mkdir -p "$out"
"$build/bin/bench_vision" --benchmark_min_time=0.3 --benchmark_format=json --benchmark_out="$out/bench_vision_ratios.json" \
  --benchmark_out_format=json >/dev/null
/usr/bin/python3 - "$out/bench_vision_ratios.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
t = {b["name"]: b for b in d["benchmarks"]}
cpu = lambda n: t[n]["cpu_time"]
real = lambda n: t[n]["real_time"]
print("vision benchmark ratios (CPU time, one run)")
for n in ("320", "640"):
    print(f"  classification {n}: {t['BM_Classify/' + n]['items_per_second'] / 1e9:.2f} pixels/ns (target >= 1)")
for w in ("320", "640"):
    for step in ("2", "1"):
        name = f"BM_BallSearchAbsent/w:{w}/step:{step}"
        for colours in ("1", "6"):
            for th, tn, f in (("1", "1 thread, CPU time", cpu), ("0", "default threads, wall time", real)):
                cv = f(f"BM_OpenCvPipeline/w:{w}/colours:{colours}/threads:{th}")
                ours = f(name)
                print(f"  ball search {w} step {step} ({ours:.0f} us) vs OpenCV {colours} colour(s), {tn} ({cv:.0f} us): {cv / ours:.1f}x")
PY
