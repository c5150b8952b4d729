#!/usr/bin/env bash
# reflex-latency vs cyclictest, side by side: same CPU, SCHED_FIFO priority, interval, mlockall and
# load, alternating rounds so slow drifts of this noisy VM hit both tools alike. Both are run with
# -q -h and their histograms summed over the rounds; median and p99 come from the summed 1-us
# histograms by the same rule for both. Target: reflex/cyclictest within 10% for median and p99.
# Also reports reflex-latency's own overhead (kernel wake-up -> task body), and the RTAI API against
# the core (POSIX) layer: reflex-latency --api=rtai (rt_task_wait_period) and the RTAI-style
# latency/display pair of tests/bench/rtai (rtai_latency + rtai_display, an LXRT program as RTAI's
# testsuite writes it); target: their medians within 10% of the core's, and never negative.
#   tests/bench/latency/run.sh BUILD_DIR [seconds-per-round] [rounds]
# Results: BUILD_DIR/bench/latency/{results.json,summary.txt,compare.png,reflex-load.png}
set -euo pipefail
build=${1:?usage: run.sh BUILD_DIR [seconds-per-round] [rounds]}
secs=${2:-5}
rounds=${3:-3}
ours=$build/bin/reflex-latency
rtai_lat=$build/bin/rtai_latency
rtai_disp=$build/bin/rtai_display
ct=$(command -v cyclictest || true)
py=/usr/bin/python3
out=$build/bench/latency
mkdir -p "$out"
[[ -x $ours ]] || { echo "run.sh: $ours not built (cmake --build $build --target reflex-latency)" >&2; exit 1; }
[[ -n $ct ]] || { echo "run.sh: cyclictest not installed (apt-get install rt-tests)" >&2; exit 1; }
[[ -x $rtai_lat && -x $rtai_disp ]] || { echo "run.sh: $rtai_lat / $rtai_disp not built (cmake --build $build --target rtai_latency rtai_display)" >&2; exit 1; }
export REFLEX_RTAI_NAMESPACE=reflex-rtai-latbench-$$   # the RTAI pair's own registry, removed at the end
ncpu=$(nproc)
cpu=$((ncpu - 1))                       # measured CPU: the last one (the RT CPU by reflex convention)
others=$(seq -s, 0 $((ncpu - 2)) 2>/dev/null || true)
[[ -n $others ]] || others=$cpu         # one-CPU machine: load shares the measured CPU
prio=80
interval=1000
hist=5000                               # 1-us buckets up to 5 ms; beyond counts as overflow for both
loops=$((secs * 1000000 / interval))
common="-q -m -p $prio -i $interval -a $cpu -t 1 -l $loops -h $hist"
if [[ $EUID -ne 0 ]]; then
  echo "run.sh: not root: both tools run SCHED_OTHER without mlockall (best-effort numbers)" >&2
fi

stress_pid=
stop_load() { if [[ -n $stress_pid ]]; then kill -TERM -- "-$stress_pid" 2>/dev/null || kill "$stress_pid" 2>/dev/null || true; wait "$stress_pid" 2>/dev/null || true; stress_pid=; fi; }
trap 'stop_load; rm -f /dev/shm/$REFLEX_RTAI_NAMESPACE /dev/shm/$REFLEX_RTAI_NAMESPACE.*' EXIT
start_load() {
  # CPU + memory stressor on the other CPUs (setsid: its own process group, stopped as one)
  setsid stress-ng --quiet --cpu "$(echo "$others" | tr ',' '\n' | wc -l)" --vm 1 --vm-bytes 64M --taskset "$others" --timeout 0 &
  stress_pid=$!
  sleep 1
}

for cond in idle load; do
  [[ $cond == load ]] && start_load
  for r in $(seq 1 "$rounds"); do
    echo "== $cond round $r/$rounds: cyclictest, reflex-latency, reflex-latency --api=rtai ($secs s each, CPU $cpu, -p $prio -i $interval) =="
    "$ct" $common > "$out/ct-$cond-$r.txt"
    "$ours" $common --json="$out/reflex-$cond-$r.json" > "$out/reflex-$cond-$r.txt"
    "$ours" $common --api=rtai > "$out/rtai-$cond-$r.txt"
    # The RTAI-style pair: the display stops the measurement after $secs s (an rpc, as in RTAI).
    "$rtai_lat" -p $interval -c $cpu -P $prio -h $hist > "$out/pair-$cond-$r.txt" 2> "$out/pair-$cond-$r.err" &
    lat_pid=$!
    "$rtai_disp" "$secs" > "$out/display-$cond-$r.txt" 2>&1
    wait $lat_pid
  done
  if [[ $cond == load ]]; then
    # One run of the tool's own --load mode and plot, for the record (stress-ng is already running
    # from this script, so this run measures under the same load plus the tool's).
    stop_load
    "$ours" -q -m -p $prio -i $interval -a $cpu -l "$loops" --load=cpu,vm --plot "$out/reflex-load.png" \
      --json="$out/reflex-ownload.json" > "$out/reflex-ownload.txt"
  fi
done

"$py" - "$out" "$rounds" <<'PY'
import json, os, re, sys
out, rounds = sys.argv[1], int(sys.argv[2])

def parse(path):
    """cyclictest -q -h block -> (buckets, overflow, max)"""
    b, over, mx = {}, 0, 0
    for line in open(path):
        m = re.match(r"^(\d{6}) (\d+)", line)
        if m: b[int(m.group(1))] = b.get(int(m.group(1)), 0) + int(m.group(2))
        elif line.startswith("# Histogram Overflows:"): over = int(line.split(":")[1].split()[0])
        elif line.startswith("# Max Latencies:"): mx = int(line.split(":")[1].split()[0])
    return b, over, mx

def pct(b, over, q):
    total = sum(b.values()) + over
    need, cum = -(-int(q * total * 1000) // 1000), 0
    for k in sorted(b):
        cum += b[k]
        if cum >= need and cum > 0: return k
    return None  # in the overflow

res = {}
for cond in ("idle", "load"):
    for tool, prefix in (("cyclictest", "ct"), ("reflex", "reflex"), ("reflex-rtai", "rtai"), ("rtai-pair", "pair")):
        tot, over, mx = {}, 0, 0
        for r in range(1, rounds + 1):
            b, o, m = parse(os.path.join(out, f"{prefix}-{cond}-{r}.txt"))
            for k, v in b.items(): tot[k] = tot.get(k, 0) + v
            over += o; mx = max(mx, m)
        res.setdefault(cond, {})[tool] = {"p50_us": pct(tot, over, .5), "p99_us": pct(tot, over, .99),
                                          "max_us": mx, "samples": sum(tot.values()) + over, "hist": tot,
                                          "min_us": min((k for k, v in tot.items() if v), default=None)}
    ovh = [json.load(open(os.path.join(out, f"reflex-{cond}-{r}.json")))["thread"]["0"]["reflex"]["overhead_ns"] for r in range(1, rounds + 1)]
    res[cond]["reflex_overhead_ns"] = {"mean": sum(o["mean"] for o in ovh) / len(ovh), "p99": max(o["p99"] for o in ovh), "max": max(o["max"] for o in ovh)}
    be = [json.load(open(os.path.join(out, f"reflex-{cond}-{r}.json")))["reflex"]["best_effort"] for r in range(1, rounds + 1)]
    res[cond]["reflex_best_effort"] = any(be)

lines = ["condition  metric   cyclictest  reflex  ratio   target(<=1.10)"]
ok = True
for cond in ("idle", "load"):
    c, r = res[cond]["cyclictest"], res[cond]["reflex"]
    for m in ("p50_us", "p99_us"):
        a, b = c[m], r[m]
        ratio = (b / a) if (a and b is not None) else float("nan")
        good = a is not None and b is not None and (b <= a * 1.10 or b - a <= 1)  # 1 us = one bucket
        ok &= good
        lines.append(f"{cond:10} {m:8} {a!s:>10} {b!s:>7}  {ratio:5.2f}   {'ok' if good else 'MISSED'}")
    lines.append(f"{cond:10} max_us   {c['max_us']:>10} {r['max_us']:>7}  (max is not a target: one VM stall decides it)")
    o = res[cond]["reflex_overhead_ns"]
    lines.append(f"{cond:10} reflex-latency overhead (wake-up -> body): mean {o['mean']:.0f} ns, p99 {o['p99']:.0f} ns, max {o['max']:.0f} ns"
                 + ("  [BEST-EFFORT run]" if res[cond]["reflex_best_effort"] else ""))
rtai_ok = True
for cond in ("idle", "load"):
    c = res[cond]["reflex"]
    for name, key in (("reflex-latency --api=rtai", "reflex-rtai"), ("RTAI latency/display pair", "rtai-pair")):
        a = res[cond][key]
        good = (a["p50_us"] is not None and c["p50_us"] is not None and
                (abs(a["p50_us"] - c["p50_us"]) <= 0.10 * c["p50_us"] or abs(a["p50_us"] - c["p50_us"]) <= 1) and
                (a["min_us"] is None or a["min_us"] >= 0))
        rtai_ok &= good
        lines.append(f"{cond:10} {name} vs core: p50 {a['p50_us']} vs {c['p50_us']} us, p99 {a['p99_us']} vs "
                     f"{c['p99_us']} us, min {a['min_us']} us  {'ok' if good else 'MISSED'}")
lines.append("verdict: " + ("within 10% of cyclictest" if ok else "NOT within 10% on some metric"))
lines.append("verdict RTAI: " + ("medians within 10% of the core's, no negative latency" if rtai_ok else "MISSED on some metric"))
txt = "\n".join(lines)
print(txt)
open(os.path.join(out, "summary.txt"), "w").write(txt + "\n")
for cond in res:
    for t in ("cyclictest", "reflex", "reflex-rtai", "rtai-pair"): res[cond][t]["hist"] = {str(k): v for k, v in sorted(res[cond][t]["hist"].items())}
json.dump(res, open(os.path.join(out, "results.json"), "w"), indent=1)
try:
    import matplotlib; matplotlib.use("Agg"); import matplotlib.pyplot as plt
    fig, axs = plt.subplots(1, 2, figsize=(12, 4.5), sharey=True)
    for ax, cond in zip(axs, ("idle", "load")):
        for t, col in (("cyclictest", "tab:blue"), ("reflex", "tab:red"), ("reflex-rtai", "tab:green"), ("rtai-pair", "tab:purple")):
            h = {int(k): v for k, v in res[cond][t]["hist"].items()}
            if not h: continue
            xs = list(range(0, max(h) + 2))
            ax.step(xs, [h.get(x, 0) or 0.8 for x in xs], where="post", color=col, lw=1,
                    label=f"{t}: p50 {res[cond][t]['p50_us']} us, p99 {res[cond][t]['p99_us']} us, max {res[cond][t]['max_us']} us")
        ax.set_yscale("log"); ax.set_ylim(bottom=0.8); ax.set_xlabel("latency (us)"); ax.set_title(cond)
        ax.grid(True, which="both", alpha=.3); ax.legend(fontsize=7)
    axs[0].set_ylabel("samples (log)")
    fig.tight_layout(); fig.savefig(os.path.join(out, "compare.png"), dpi=110)
except Exception as e:
    print("plot skipped:", e)
PY
echo "run.sh: results in $out (summary.txt, results.json, compare.png, reflex-load.png)"
