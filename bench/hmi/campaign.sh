#!/usr/bin/env bash
# bench/hmi: a campaign that can resolve a small growth of the p99 (issue 12's
# bar: objects -> grasps p99 grows by <= 1 ms with both viewers and a client
# each): many short runs, base and both alternating (the order flips from one
# locked chunk to the next), every command's latency kept (VG_BENCH_RAW), then
# campaign_stats.mjs pools them per variant and bootstraps over the pairs.
# Each chunk is one run of hmi_bench.mjs (under ~10 minutes), holding the lock
# file VG_BENCH_LOCK when it is set (on a machine shared with other timing runs,
# so that they take turns between chunks), inside the command prefix
# VG_BENCH_ISOLATE when it is set (e.g. a script that gives the run a private
# network namespace and /dev/shm).
# Usage: bench/hmi/campaign.sh BUILD_DIR RAW.jsonl [CHUNKS] [PAIRS_PER_CHUNK] [RATE_HZ] [SECONDS]
#   defaults: 3 chunks of 8 pairs of 20 s windows at 30 Hz (about 9 minutes a chunk).
#   Appends to RAW.jsonl (a campaign can be resumed or extended), then prints the statistics.
#   Environment: VG_BENCH_DOMAIN, VG_BENCH_HMI_PORT, VG_BENCH_WS_PORT (as hmi_bench.mjs),
#   VG_BENCH_LOCK (a lock file for flock; unset or empty: no lock), VG_BENCH_ISOLATE (a command prefix; unset: none).
set -euo pipefail
build=${1:?usage: campaign.sh BUILD_DIR RAW.jsonl [CHUNKS] [PAIRS] [RATE_HZ] [SECONDS]}
raw=$(realpath -m "${2:?RAW.jsonl}")
chunks=${3:-3} pairs=${4:-8} rate=${5:-30} seconds=${6:-20}
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=lib.sh
source "$here/lib.sh"
first=$(grep -c '^{' "$raw" 2>/dev/null || true)
for ((c = 1; c <= chunks; ++c)); do
  label="$(date -u +%H%M%S)-$c"
  order=base,both
  if (( (c + first) % 2 == 0 )); then order=both,base; fi
  echo "campaign: chunk $c of $chunks ($label, $order), $(vg_bench_load)"
  vg_bench_windows "$build" "$rate" "$seconds" "$pairs" "$order" "$raw" "$label"
done
echo "campaign: done $(vg_bench_load)"
node "$here/campaign_stats.mjs" "$raw"
