#!/usr/bin/env bash
# Large clouds between two processes on one host, p99 and not only the median:
# 640x480 and 1280x720 vg::PointCloud samples at 30 Hz, reliable keep_last 4,
# through each middleware's shipped settings (runtime/transport: Fast DDS SHM
# 32 MiB segment + UDP 4 MiB buffers, or UDP only; Cyclone UDP with the tuned
# fragment and buffer sizes), the runtime's Fast DDS data sharing (the same CDR
# bytes, the topic bounded by qos.max_sample_bytes), and Fast DDS data sharing
# with loaned samples of a bounded plain type (bench/runtime/zero_copy), and the
# best case of a loaned path for vg::PointCloud in the runtime (cdr_loan_bench:
# a plain frame of CDR bytes, the cloud encoded into the loan and decoded from
# it; not in the runtime, see deploy/large-samples.md) with its controls (the
# writer's copy, both copies of the runtime's data sharing). Both processes are pinned to
# core 0 while a CPU hog spins on core 1 (the other core, as perception would).
# Prints a markdown table. Usage: large_samples.sh BIN_DIR [SAMPLES=300] [DOMAIN=97]
set -euo pipefail
BIN=$1
SAMPLES=${2:-300}
DOMAIN=${3:-97}
taskset -c 1 bash -c 'while :; do :; done' &
HOG=$!
trap 'kill $HOG 2>/dev/null || true' EXIT

row() {  # row PATH SIZE -- COMMAND...: runs it on core 0 and prints its table row
  local path=$1 size=$2; shift 3
  local line
  line=$(taskset -c 0 "$@" 2>&1 | grep -m1 'latency median' || true)
  if [[ -z "$line" ]]; then
    echo "| $path | $size | (no result) | | | |"
    return
  fi
  local recv med p99 max
  recv=$(sed -E 's/.*sent ([0-9]+) received ([0-9]+).*/\2 \/ \1/' <<<"$line")
  med=$(sed -E 's/.*median ([0-9.]+) ms.*/\1/' <<<"$line")
  p99=$(sed -E 's/.*p99 ([0-9.]+) ms.*/\1/' <<<"$line")
  max=$(sed -E 's/.*max ([0-9.]+) ms.*/\1/' <<<"$line")
  echo "| $path | $size | $recv | $med ms | $p99 ms | $max ms |"
}

echo "| path (two processes, both on core 0, CPU hog on core 1) | cloud | received | median | p99 | max |"
echo "|---|---|---|---|---|---|"
for size in 640x480 1280x720; do
  row "Fast DDS, today's path (vg::PointCloud CDR, SHM + UDP)" "$size" -- "$BIN/transport_bench" "$SAMPLES" "$DOMAIN" --pair fastdds fastdds --size "$size"
  row "Fast DDS, runtime data sharing (vg::PointCloud CDR, qos.max_sample_bytes)" "$size" -- "$BIN/transport_bench" "$SAMPLES" "$DOMAIN" --pair fastdds fastdds --data-sharing --size "$size"
  row "Fast DDS, UDP only" "$size" -- "$BIN/transport_bench" "$SAMPLES" "$DOMAIN" --pair fastdds fastdds --udp-only --size "$size"
  row "Cyclone DDS (UDP, tuned)" "$size" -- "$BIN/transport_bench" "$SAMPLES" "$((DOMAIN + 1))" --pair cyclonedds cyclonedds --size "$size"
  row "Fast DDS data sharing, loaned samples (bounded plain type)" "$size" -- "$BIN/zero_copy_bench" --size "$size" --samples "$SAMPLES" --domain "$((DOMAIN + 2))"
  row "Fast DDS data sharing, loaned CDR frame (vg::PointCloud encoded into the loan, decoded from it)" "$size" -- "$BIN/cdr_loan_bench" --size "$size" --samples "$SAMPLES" --domain "$((DOMAIN + 2))"
  row "Fast DDS data sharing, loaned CDR frame, the writer's copy (encoded into a buffer, copied into the loan)" "$size" -- "$BIN/cdr_loan_bench" --size "$size" --samples "$SAMPLES" --domain "$((DOMAIN + 2))" --copies writer
  row "Fast DDS data sharing, loaned CDR frame, both copies (control: the runtime data sharing's copies)" "$size" -- "$BIN/cdr_loan_bench" --size "$size" --samples "$SAMPLES" --domain "$((DOMAIN + 2))" --copies both
done
# What a loaned plain type sends to a reader that cannot share (another host,
# Cyclone DDS): its fixed size, whatever the sample holds.
echo
taskset -c 0 "$BIN/cdr_loan_bench" --size 640x480 --cloud 320x240 --samples 30 --domain "$((DOMAIN + 2))" --probe-wire 2>&1 \
  | grep -m1 '^wire probe' | sed 's/^wire probe: /Wire probe (cdr_loan_bench --probe-wire, a 320x240 cloud in the frame bounded for 640x480): /' || true
echo
echo "$SAMPLES samples per row at 30 Hz; latency from the writer's clock before serialising (or loaning) to the reader's decoded (or taken) sample: the runtime's rows and the loaned CDR frame include encoding and decoding the vg::PointCloud, the loaned plain-type row neither."
