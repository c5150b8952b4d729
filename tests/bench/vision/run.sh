#!/usr/bin/env bash
# Vision benchmark ratios from one bench_vision run: the robot's front ball detector against the
# OpenCV pipeline (YUYV->BGR->HSV, inRange, connectedComponentsWithStats) frame by frame (ball-free,
# near and far ball, all orange, orange specks, noise sigma 16) at 320x240 and 640x480, the
# smallest ratio of them (the issue's "never slower on any frame"), OpenCV on its default thread
# count on the ball-free frame; and classification in pixels/ns.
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
/usr/bin/python3 - "$out/bench_vision_ratios.json" "$out/bench_vision.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
t = {b["name"]: b for b in d["benchmarks"]}
cpu = lambda n: t[n]["cpu_time"]
real = lambda n: t[n]["real_time"]
frames = ["absent", "near_ball", "far_ball", "all_orange", "specks", "noise16"]
print("vision benchmark: the robot's front ball detector vs the OpenCV chain (ball colour, 1 thread),")
print("same frame, CPU time (one run)")
for n in ("320", "640"):
    print(f"  classification {n}: {t['BM_Classify/' + n]['items_per_second'] / 1e9:.2f} pixels/ns (target >= 1)")
print(f"  {'frame':<11} {'size':>4} {'ours us':>8} {'OpenCV us':>10} {'ratio':>7}  found")
rows, worst = [], None
for w in ("320", "640"):
    for i, f in enumerate(frames):
        b = t[f"BM_BallSearch/frame:{i}/w:{w}"]
        cv = cpu(f"BM_OpenCvPipeline/frame:{i}/w:{w}/colours:1/threads:1")
        r = cv / b["cpu_time"]
        rows.append({"frame": f, "width": int(w), "ours_us": b["cpu_time"], "opencv_us": cv, "ratio": r,
                     "found": bool(b.get("found", 0)), "budget_hit": bool(b.get("budget_hit", 0))})
        worst = r if worst is None else min(worst, r)
        print(f"  {f:<11} {w:>4} {b['cpu_time']:8.1f} {cv:10.1f} {r:6.1f}x  {'yes' if b.get('found') else 'no'}"
              + ("  (pixel cap hit)" if b.get("budget_hit") else ""))
print(f"  slowest frame relative to OpenCV: {worst:.1f}x faster (target: never slower, >= 1x)")
for w in ("320", "640"):
    ours = real(f"BM_BallSearch/frame:0/w:{w}")
    for colours in ("1", "6"):
        cv = real(f"BM_OpenCvPipeline/frame:0/w:{w}/colours:{colours}/threads:0")
        print(f"  ball-free {w} vs OpenCV {colours} colour(s) on its default threads, wall time: {cv / ours:.1f}x")
json.dump({"frames": rows, "slowest_ratio": worst}, open(sys.argv[2], "w"), indent=1)
PY
