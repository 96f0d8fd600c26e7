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
# shellcheck source=lib.sh
source "$here/lib.sh"
echo "sched_delay: $(vg_bench_load)"
vg_bench_windows "$build" "$rate" "$seconds" "$pairs" base,both "$out/raw.jsonl" "sched-$(date -u +%H%M%S)" \
  "perf sched record -q -o $out/sched.{variant}.{pair}.{pid}.data -- sleep {seconds}"
echo "sched_delay: done $(vg_bench_load)"
nice -n 19 python3 "$here/sched_delay.py" "$out"
