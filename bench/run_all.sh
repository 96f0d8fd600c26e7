#!/usr/bin/env bash
# Runs every benchmark (make bench). Usage: bench/run_all.sh BUILD_DIR
# Each benchmark prints its own table; numbers go to docs/benchmarks.md by hand
# with the command that produced them.
set -euo pipefail
BUILD_DIR="${1:-build}"
BIN="$BUILD_DIR/bin"
cd "$(dirname "$0")/.."

run() {
  echo
  echo "=== $* ==="
  "$@"
}

# Synthetic camera: render time of the 3-object demo scene.
run "$BIN/vacgrasp_bench_render" --frames 30
# Perception accuracy on synthetic Table I scenes (paper's five objects and rotations).
run "$BIN/vacgrasp_bench_accuracy" --seeds 5 --distances 0.6,0.7,0.8,0.9,1.0
# The same perception on touching, stacked and floor-beyond-the-table scenes.
for scene in touching_objects stacked_boxes floor_beyond_table; do
  run "$BIN/vacgrasp_bench_accuracy" --scene "config/scenes/$scene.yaml" --seeds 5
done
# Grasp solver: fixed-pose LP per backend and optimal pose per solver (one thread).
run "$BIN/vacgrasp_grasp_bench" 200
# Runtime transport: 640x480 clouds at 30 Hz, same participant and across participants.
run "$BIN/transport_bench" 200
# MCAP recording: the writer alone (to local disk, fsync'd), then through Fast DDS
# (60 s of 640x480 clouds at 30 Hz, and as fast as possible), and playback timing.
run "$BIN/vacgrasp_mcap_writer_bench" --dir "$BUILD_DIR" --frames 600 --compression none
run "$BIN/vacgrasp_mcap_writer_bench" --dir "$BUILD_DIR" --frames 600 --compression zstd
if [ -d ../shared/data/real/mosd ]; then
  run "$BIN/vacgrasp_mcap_writer_bench" --dir "$BUILD_DIR" --frames 600 --compression lz4 --real ../shared/data/real/mosd
fi
run "$BIN/vacgrasp_mcap_record_bench" --dir "$BUILD_DIR" --rate 30 --frames 1800
run "$BIN/vacgrasp_mcap_record_bench" --dir "$BUILD_DIR" --rate 0 --frames 600
run "$BIN/vacgrasp_mcap_play_bench" --dir "$BUILD_DIR" --messages 300
# Perception: per-stage timing on one core next to the classic PCL chain (same
# cloud, same binary), then the mOSD segmentation scores (skips without the data).
run env OMP_NUM_THREADS=1 taskset -c 0 "$BIN/perception_speed_bench" 50
run "$BIN/perception_mosd_bench"
# The closed pick cycle: success on 500 random scenes (safety factor 1.2 and 1.0), Tables II/III.
run bash bench/cell/run.sh "$BUILD_DIR" 500
# PLC bridge: trigger-to-RESULT_VALID at the PLC side (pymodbus, 10 ms polling) on the demo cell, 200 cycles.
run /usr/bin/python3 bench/plc/plc_latency.py "$BUILD_DIR" --graph config/graphs/cell.yaml --cycles 200
# Operator page and Foxglove bridge: their cost on the demo cell at 30 Hz (npm ci of the HMI tests' lock file).
run "$BIN/vacgrasp_hmi_work_bench" 30 && run bash bench/hmi/run.sh "$BUILD_DIR" 30 30
# Soak: the demo graph at 30 Hz for 10 minutes (RSS, p99 per minute, drops).
run bash bench/soak/soak.sh "$BUILD_DIR" 600 30
