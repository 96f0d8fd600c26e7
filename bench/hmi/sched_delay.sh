#!/usr/bin/env bash
# bench/hmi: the scheduling delay of the demo cell's threads, base against both
# viewers with a client each (perf sched record over each window of
# hmi_bench.mjs, system-wide; then sched_delay.py). One locked run.
# Usage: bench/hmi/sched_delay.sh BUILD_DIR OUT_DIR [PAIRS] [RATE_HZ] [SECONDS]
#   defaults: 4 pairs of 15 s windows at 30 Hz (about 5 minutes). Needs perf and root.
set -euo pipefail
build=${1:?usage: sched_delay.sh BUILD_DIR OUT_DIR [PAIRS] [RATE_HZ] [SECONDS]}
out=$(realpath -m "${2:?OUT_DIR}"); mkdir -p "$out"
pairs=${3:-4} rate=${4:-30} seconds=${5:-15}
here=$(cd "$(dirname "$0")" && pwd)
lock=${VG_BENCH_LOCK:-}
isolate=()
if [[ -n "${VG_BENCH_ISOLATE:-}" ]]; then read -r -a isolate <<< "$VG_BENCH_ISOLATE"; fi
cmd=("${isolate[@]}" env VG_BENCH_DURING="perf sched record -q -o $out/sched.{variant}.{pair}.{pid}.data -- sleep {seconds}"
     VG_BENCH_RAW="$out/raw.jsonl" VG_BENCH_CHUNK="sched-$(date -u +%H%M%S)" VG_BENCH_WARMUP_S="${VG_BENCH_WARMUP_S:-4}"
     VG_BENCH_DISCOVERY_S="${VG_BENCH_DISCOVERY_S:-3}" VG_BENCH_DOMAIN="${VG_BENCH_DOMAIN:-19}"
     VG_BENCH_HMI_PORT="${VG_BENCH_HMI_PORT:-18099}" VG_BENCH_WS_PORT="${VG_BENCH_WS_PORT:-18799}"
     bash "$here/run.sh" "$build" "$rate" "$seconds" "$pairs" base,both)
echo "sched_delay: $(date -u +%H:%M:%S) UTC, load average $(cut -d' ' -f1-3 /proc/loadavg)"
if [[ -n "$lock" ]]; then flock "$lock" "${cmd[@]}"; else "${cmd[@]}"; fi
echo "sched_delay: done $(date -u +%H:%M:%S) UTC, load average $(cut -d' ' -f1-3 /proc/loadavg)"
nice -n 19 python3 "$here/sched_delay.py" "$out"
