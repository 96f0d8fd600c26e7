# bench/hmi/lib.sh: sourced by campaign.sh, sched_delay.sh and write_time.sh.
#
# vg_bench_windows BUILD RATE_HZ SECONDS PAIRS ORDER RAW CHUNK [DURING]
#   One run of run.sh (hmi_bench.mjs: PAIRS pairs of SECONDS windows at
#   RATE_HZ, variants in ORDER, e.g. base,both), every command's latency
#   appended to RAW under the label CHUNK; DURING, when given, is the command
#   hmi_bench.mjs runs beside each window (perf). The run holds the lock file
#   VG_BENCH_LOCK when it is set (so that timing runs on a shared machine take
#   turns) and runs inside the command prefix VG_BENCH_ISOLATE when it is set
#   (e.g. a private network namespace and /dev/shm). The DDS domain and the
#   ports come from VG_BENCH_DOMAIN, VG_BENCH_HMI_PORT, VG_BENCH_WS_PORT.
vg_bench_windows() {
  local build=$1 rate=$2 seconds=$3 pairs=$4 order=$5 raw=$6 chunk=$7 during=${8:-}
  local here isolate=() run_env=()
  here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
  if [[ -n "${VG_BENCH_ISOLATE:-}" ]]; then read -r -a isolate <<< "$VG_BENCH_ISOLATE"; fi
  if [[ -n "$during" ]]; then run_env+=(VG_BENCH_DURING="$during"); fi
  run_env+=(VG_BENCH_RAW="$raw" VG_BENCH_CHUNK="$chunk" VG_BENCH_WARMUP_S="${VG_BENCH_WARMUP_S:-4}"
            VG_BENCH_DISCOVERY_S="${VG_BENCH_DISCOVERY_S:-3}" VG_BENCH_DOMAIN="${VG_BENCH_DOMAIN:-19}"
            VG_BENCH_HMI_PORT="${VG_BENCH_HMI_PORT:-18099}" VG_BENCH_WS_PORT="${VG_BENCH_WS_PORT:-18799}")
  local cmd=("${isolate[@]}" env "${run_env[@]}" bash "$here/run.sh" "$build" "$rate" "$seconds" "$pairs" "$order")
  if [[ -n "${VG_BENCH_LOCK:-}" ]]; then flock "$VG_BENCH_LOCK" "${cmd[@]}"; else "${cmd[@]}"; fi
}

# vg_bench_load: the clock and the load average, for the log lines.
vg_bench_load() { echo "$(date -u +%H:%M:%S) UTC, load average $(cut -d' ' -f1-3 /proc/loadavg)"; }
