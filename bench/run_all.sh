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
# Grasp solver: fixed-pose LP per backend and optimal pose per solver (one thread).
run "$BIN/vacgrasp_grasp_bench" 200
# Runtime transport: 640x480 clouds at 30 Hz, same participant and across participants.
run "$BIN/transport_bench" 200
