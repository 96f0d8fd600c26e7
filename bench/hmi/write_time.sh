#!/usr/bin/env bash
# bench/hmi: the duration of every DataWriter::write() on the demo cell's
# threads, base against both viewers with a client each: a uprobe on Fast
# DDS's DataWriter::write(void*) entry and return (tracefs, root), recorded
# with perf for each window of hmi_bench.mjs (only the cell's process), then
# write_time.py. The probes are removed at the end. One locked run.
# Usage: bench/hmi/write_time.sh BUILD_DIR OUT_DIR [PAIRS] [RATE_HZ] [SECONDS]
#   defaults: 3 pairs of 12 s windows at 30 Hz (about 3 minutes).
set -euo pipefail
build=${1:?usage: write_time.sh BUILD_DIR OUT_DIR [PAIRS] [RATE_HZ] [SECONDS]}
out=$(realpath -m "${2:?OUT_DIR}"); mkdir -p "$out"
pairs=${3:-3} rate=${4:-30} seconds=${5:-12}
here=$(cd "$(dirname "$0")" && pwd)
lock=${VG_BENCH_LOCK:-}
isolate=()
if [[ -n "${VG_BENCH_ISOLATE:-}" ]]; then read -r -a isolate <<< "$VG_BENCH_ISOLATE"; fi
lib=$(realpath "$(ldd "$build/bin/vacgrasp" | awk '/libfastrtps/ {print $3}')")
sym=_ZN8eprosima7fastdds3dds10DataWriter5writeEPv
# The symbol's address is its file offset in this library (text segment at offset = address).
off=$(nm -D --defined-only "$lib" | awk -v s="$sym" '$3 ~ "^"s"@" {print "0x"$1}')
[[ -n "$off" ]] || { echo "write_time.sh: $sym not found in $lib" >&2; exit 1; }
events=/sys/kernel/tracing/uprobe_events
echo "p:vgbench_write/w $lib:$off" >> "$events"
echo "r:vgbench_write/wr $lib:$off" >> "$events"
trap 'echo "-:vgbench_write/w" >> "$events"; echo "-:vgbench_write/wr" >> "$events"' EXIT
cmd=("${isolate[@]}" env VG_BENCH_DURING="perf record -q --switch-events -e vgbench_write:w -e vgbench_write:wr -p {pid} -o $out/w.{variant}.{pair}.{pid}.data -- sleep {seconds}"
     VG_BENCH_RAW="$out/raw.jsonl" VG_BENCH_CHUNK="write-$(date -u +%H%M%S)" VG_BENCH_WARMUP_S="${VG_BENCH_WARMUP_S:-4}"
     VG_BENCH_DISCOVERY_S="${VG_BENCH_DISCOVERY_S:-3}" VG_BENCH_DOMAIN="${VG_BENCH_DOMAIN:-19}"
     VG_BENCH_HMI_PORT="${VG_BENCH_HMI_PORT:-18099}" VG_BENCH_WS_PORT="${VG_BENCH_WS_PORT:-18799}"
     bash "$here/run.sh" "$build" "$rate" "$seconds" "$pairs" base,both)
echo "write_time: $(date -u +%H:%M:%S) UTC, load average $(cut -d' ' -f1-3 /proc/loadavg)"
if [[ -n "$lock" ]]; then flock "$lock" "${cmd[@]}"; else "${cmd[@]}"; fi
echo "write_time: done $(date -u +%H:%M:%S) UTC, load average $(cut -d' ' -f1-3 /proc/loadavg)"
nice -n 19 python3 "$here/write_time.py" "$out"
