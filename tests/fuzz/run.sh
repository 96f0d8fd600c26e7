#!/usr/bin/env bash
# Runs every fuzz target of BUILD_DIR (default build-fuzz) for SECONDS each
# (default 60), from its committed seeds (tests/fuzz/corpus/<target>/) into a
# working corpus in BUILD_DIR/fuzz-corpus/<target>/. Prints one line per
# target (executions, coverage, corpus, crashes) and exits non-zero when any
# target found a crash, a leak, a timeout or an out-of-memory input: the
# input is then in BUILD_DIR/fuzz-artifacts/<target>/ (add it as a regression
# test once fixed).
set -u
build_dir=${1:-build-fuzz}
seconds=${2:-60}
here=$(cd "$(dirname "$0")" && pwd)
failed=0
printf '%-14s %12s %8s %8s %8s %s\n' target executions cov ft corpus result
for exe in "$build_dir"/bin/fuzz_*; do
  [ -x "$exe" ] || continue
  target=$(basename "$exe")
  corpus="$build_dir/fuzz-corpus/$target"
  artifacts="$build_dir/fuzz-artifacts/$target"
  mkdir -p "$corpus" "$artifacts"
  log="$build_dir/fuzz-$target.log"
  seeds="$here/corpus/$target"
  [ -d "$seeds" ] || seeds=""
  # -rss_limit_mb / -malloc_limit_mb: a tiny input that asks for gigabytes is a bug.
  "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" $seeds > "$log" 2>&1
  rc=$?
  execs=$(grep -a 'stat::number_of_executed_units' "$log" | awk '{print $2}' | tail -1)
  cov=$(grep -aoE 'cov: [0-9]+' "$log" | tail -1 | awk '{print $2}')
  ft=$(grep -aoE 'ft: [0-9]+' "$log" | tail -1 | awk '{print $2}')
  units=$(ls "$corpus" | wc -l)
  if [ $rc -eq 0 ]; then result="0 crashes"; else result="FAILED (rc $rc, see $log)"; failed=1; fi
  printf '%-14s %12s %8s %8s %8s %s\n' "$target" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$units" "$result"
done
exit $failed
