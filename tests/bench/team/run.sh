#!/usr/bin/env bash
# Team benchmark (issue 6), run by tests/bench/run-all with the build dir as $1:
#  1. RTDB write on robot1 -> visible in robot2's RTDB over loopback: end to end (includes the
#     wait for robot1's TDMA slot, up to one team period) and transport (robot1's DDS write ->
#     robot2's RTDB write), p50/p99 — next to Cyclone's own ddsperf ping-pong measured in the same
#     run (one-way = RTT/2) and to the cold reference: plain Cyclone (team-bench-probe cold-pub /
#     cold-sub: the team's type, QoS and profile, a listener) at the team's rate, 10 Hz — the
#     honest comparison, since the bridge's samples also find cold caches and sleeping threads.
#     Targets: transport within 1.5x of ddsperf's one-way, and no slower than the cold reference.
#     (robot2 adds its transit estimate, half the round trip, to received ages; the probe's
#     "transport" = e2e - age at robot2 therefore leaves out that estimate, and this script adds
#     it back from robot2's status.)
#  2. Bridge CPU use with 5 agents x 10 shared items (tests/bench/team/bench_team.conf).
# Results: <build>/bench/team/results.json, latency.csv and latency.png.
set -euo pipefail
build=$(cd "${1:?usage: run.sh BUILD_DIR}" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../../.." && pwd)
out=$build/bench/team
mkdir -p "$out"
bin=$build/bin
profile=$src/config/dds/loopback.xml
conf=$src/config/rtdb.conf
tag=bench$$
domain=$((170 + $$ % 40))
pids=()
cleanup() {
  for p in "${pids[@]:-}"; do [[ -n "$p" ]] && kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -f /dev/shm/reflex.bench.$tag.* 2>/dev/null || true
}
trap cleanup EXIT

bridge() {  # bridge AGENT CONF [extra...]
  local agent=$1 c=$2; shift 2
  "$bin/reflex-bridge" --agent "$agent" --team "$tag" --domain "$domain" --profile "$profile" \
    --rtdb-conf "$c" --rtdb-name "reflex.bench.$tag.$agent" --quiet "$@" >/dev/null &
  pids+=($!)
}

echo "== team: RTDB -> RTDB latency over loopback (robot1 -> robot2, BALL_OM, team period 100 ms) =="
"$bin/team-bench-probe" fill --conf "$conf" --agent robot1 --region "reflex.bench.$tag.robot1"
"$bin/team-bench-probe" fill --conf "$conf" --agent robot2 --region "reflex.bench.$tag.robot2"
bridge robot1 "$conf"
"$bin/reflex-bridge" --agent robot2 --team "$tag" --domain "$domain" --profile "$profile" --rtdb-conf "$conf" \
  --rtdb-name "reflex.bench.$tag.robot2" --json --status-ms 500 > "$out/robot2_status.jsonl" &
pids+=($!)
sleep 1.5   # discovery (start-up only; the measurement itself polls)
lat=$("$bin/team-bench-probe" latency --conf "$conf" --region-a "reflex.bench.$tag.robot1" \
      --region-b "reflex.bench.$tag.robot2" -n "${TEAM_BENCH_N:-150}" --csv "$out/latency.csv")
cleanup; pids=()

echo "== cold reference: plain Cyclone, RtdbItem, team QoS, 10 Hz, listener, 100 samples =="
"$bin/team-bench-probe" cold-sub --profile "$profile" --domain $((domain + 2)) --team "$tag" -n "${TEAM_BENCH_COLD_N:-100}" \
  --wait-s 30 > "$out/cold.json" &
pids+=($!)
sleep 0.3
"$bin/team-bench-probe" cold-pub --profile "$profile" --domain $((domain + 2)) --team "$tag" -n "${TEAM_BENCH_COLD_N:-100}" --hz 10
wait "${pids[-1]}" || true
cleanup; pids=()

echo "== ddsperf ping-pong, same profile, 64-byte samples, waitset, 8 s =="
export CYCLONEDDS_URI=file://$profile
ddsdom=$((domain + 1))
timeout 12 ddsperf -D 9 -i "$ddsdom" pong waitset >/dev/null 2>&1 &
pids+=($!)
ping_out=$(timeout 12 ddsperf -D 8 -i "$ddsdom" ping 50Hz size 64 waitset 2>&1 || true)
unset CYCLONEDDS_URI
cleanup; pids=()
printf '%s\n' "$ping_out" > "$out/ddsperf_ping.txt"

echo "== bridge CPU: 5 agents x 10 shared items, team period 100 ms, 10 s =="
bconf=$here/bench_team.conf
for a in robot1 robot2 robot3 robot4 robot5; do
  "$bin/team-bench-probe" fill --conf "$bconf" --agent "$a" --region "reflex.bench.$tag.$a"
  bridge "$a" "$bconf"
done
sleep 2    # discovery and TDMA settling, not measured
hz=$(getconf CLK_TCK)
ticks() { local t=0; for p in "${pids[@]}"; do t=$((t + $(awk '{print $14 + $15}' /proc/$p/stat))); done; echo $t; }
t0=$(ticks); s0=$(date +%s.%N)
sleep 10
t1=$(ticks); s1=$(date +%s.%N)
cpu=$(awk -v a="$t0" -v b="$t1" -v s="$s0" -v e="$s1" -v hz="$hz" 'BEGIN { printf "%.2f", 100 * (b - a) / hz / (e - s) / 5 }')
cleanup; pids=()

printf '{"latency": %s, "cold": %s, "bridge_cpu_percent_per_agent": %s, "agents": 5, "shared_items": 10}\n' "$lat" "$(cat "$out/cold.json")" "$cpu" > "$out/results.json"
/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
r = json.load(open(out + "/results.json"))
# ddsperf prints one line per second: "... size 64 mean Xus min Xus 50% Xus 90% Xus 99% Xus max Xus cnt N".
# The first second includes discovery and is dropped; median of the per-second p50s, max of the p99s.
p50s, p99s = [], []
for line in open(out + "/ddsperf_ping.txt"):
    f = line.split()
    if "size" in f and "50%" in f and "99%" in f:
        p50s.append(float(f[f.index("50%") + 1].rstrip("us")))
        p99s.append(float(f[f.index("99%") + 1].rstrip("us")))
p50s, p99s = p50s[1:], p99s[1:]
dds = {"rtt_p50_us": sorted(p50s)[len(p50s) // 2], "rtt_p99_us": max(p99s), "intervals": len(p50s)} if p50s else {}
r["ddsperf"] = dds
lat = r["latency"]
# robot2's transit estimate for robot1 (added to the ages it stores): add it back to "transport".
transit_us = 0.0
for line in open(out + "/robot2_status.jsonl"):
    try:
        s = json.loads(line)
    except ValueError:
        continue
    for a in s.get("agents", []):
        if a.get("name") == "robot1" and "link" in a:
            transit_us = a["link"]["transit_ms"] * 1000
r["transit_estimate_us"] = transit_us
for k in ("p50", "p90", "p99", "max"):
    lat["transport_us"][k] += transit_us
cold = r["cold"]["one_way_us"]
one_way = dds.get("rtt_p50_us", float("nan")) / 2
print(f"{'measure':44s} {'p50 us':>10s} {'p99 us':>10s}")
print(f"{'RTDB->RTDB end to end (incl. TDMA slot wait)':44s} {lat['e2e_us']['p50']:10.1f} {lat['e2e_us']['p99']:10.1f}")
print(f"{'RTDB->RTDB transport (DDS write->RTDB write)':44s} {lat['transport_us']['p50']:10.1f} {lat['transport_us']['p99']:10.1f}")
print(f"{'ddsperf ping-pong RTT':44s} {dds.get('rtt_p50_us', float('nan')):10.1f} {dds.get('rtt_p99_us', float('nan')):10.1f}")
print(f"{'ddsperf one-way (RTT/2)':44s} {one_way:10.1f} {dds.get('rtt_p99_us', float('nan'))/2:10.1f}")
print(f"{'cold reference one-way (plain Cyclone, 10 Hz)':44s} {cold['p50']:10.1f} {cold['p99']:10.1f}")
r["transport_vs_cold_p50"] = lat['transport_us']['p50'] / cold['p50'] if cold['p50'] > 0 else float("nan")
print(f"transport p50 / cold reference p50 = {r['transport_vs_cold_p50']:.2f} (target <= 1.0); transit estimate added back: {transit_us:.1f} us")
ratio = lat['transport_us']['p50'] / one_way if one_way == one_way and one_way > 0 else float('nan')
r["transport_vs_ddsperf_one_way_p50"] = ratio
print(f"transport p50 / ddsperf one-way p50 = {ratio:.2f} (target <= 1.5)   samples {lat['n']} lost {lat['lost']}")
print(f"bridge CPU, 5 agents x 10 shared items: {r['bridge_cpu_percent_per_agent']:.2f} % of one core per bridge")
json.dump(r, open(out + "/results.json", "w"), indent=1)
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import csv
    rows = list(csv.DictReader(open(out + "/latency.csv")))
    e2e = [float(x["e2e_us"]) / 1000 for x in rows]
    tr = [float(x["transport_us"]) + transit_us for x in rows]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].hist(e2e, bins=40); ax[0].set_xlabel("end to end, ms (includes TDMA slot wait)"); ax[0].set_ylabel("samples")
    ax[1].hist(tr, bins=40, label="bridge transport")
    ax[1].axvline(one_way, color="r", label="ddsperf one-way p50"); ax[1].set_xlabel("transport, us"); ax[1].legend()
    fig.suptitle("RTDB write on robot1 -> visible in robot2's RTDB (loopback)")
    fig.tight_layout(); fig.savefig(out + "/latency.png", dpi=90)
    print("plot:", out + "/latency.png")
except Exception as e:  # no matplotlib: numbers only
    print("no plot:", e)
PY
