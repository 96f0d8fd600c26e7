#!/usr/bin/env bash
# The pick success benchmark (issue 10): the closed loop on N random scenes with the
# planner's safety factor 1.2 and 1.0, then the paper's Tables II/III as outcomes.
# Usage: bench/cell/run.sh [BUILD_DIR] [SCENES]; writes BUILD_DIR/pick_success.md and prints it.
set -euo pipefail
BUILD_DIR="${1:-build}"
SCENES="${2:-500}"
BIN="$BUILD_DIR/bin/vacgrasp_pick_success_bench"
OUT="$BUILD_DIR/pick_success.md"
cd "$(dirname "$0")/../.."
"$BIN" --scenes "$SCENES" --threads 3 --safety-factor 1.2 --out "$BUILD_DIR/pick_success_sf12.md" > /dev/null &
a=$!
"$BIN" --scenes "$SCENES" --threads 3 --safety-factor 1.0 --out "$BUILD_DIR/pick_success_sf10.md" > /dev/null &
b=$!
wait $a $b
"$BIN" --tables --out "$BUILD_DIR/pick_success_tables.md" > /dev/null
{
  echo "commit $(git rev-parse --short HEAD 2>/dev/null || echo '?'), $(date -u +%Y-%m-%dT%H:%MZ), load average $(cut -d' ' -f1-3 /proc/loadavg)"
  echo
  cat "$BUILD_DIR/pick_success_sf12.md"
  echo
  cat "$BUILD_DIR/pick_success_sf10.md"
  echo
  cat "$BUILD_DIR/pick_success_tables.md"
} > "$OUT"
cat "$OUT"
