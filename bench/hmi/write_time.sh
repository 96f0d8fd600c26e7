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
# shellcheck source=lib.sh
source "$here/lib.sh"
lib=$(realpath "$(ldd "$build/bin/vacgrasp" | awk '/libfastrtps/ {print $3}')")
sym=_ZN8eprosima7fastdds3dds10DataWriter5writeEPv
# The symbol's address is its file offset in this library (text segment at offset = address).
off=$(nm -D --defined-only "$lib" | awk -v s="$sym" '$3 ~ "^"s"@" {print "0x"$1}')
[[ -n "$off" ]] || { echo "write_time.sh: $sym not found in $lib" >&2; exit 1; }
events=/sys/kernel/tracing/uprobe_events
echo "p:vgbench_write/w $lib:$off" >> "$events"
echo "r:vgbench_write/wr $lib:$off" >> "$events"
trap 'echo "-:vgbench_write/w" >> "$events"; echo "-:vgbench_write/wr" >> "$events"' EXIT
echo "write_time: $(vg_bench_load)"
vg_bench_windows "$build" "$rate" "$seconds" "$pairs" base,both "$out/raw.jsonl" "write-$(date -u +%H%M%S)" \
  "perf record -q --switch-events -e vgbench_write:w -e vgbench_write:wr -p {pid} -o $out/w.{variant}.{pair}.{pid}.data -- sleep {seconds}"
echo "write_time: done $(vg_bench_load)"
nice -n 19 python3 "$here/write_time.py" "$out"
