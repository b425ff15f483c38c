#!/bin/bash
# Runs every libFuzzer harness of build/fuzz for a bounded time on a copy of
# its seed corpus (tests/fuzz/corpus/<harness>), two at a time, and fails on
# any crash, leak, timeout, out-of-memory or sanitizer report. Prints, per
# harness, the executions and the coverage libFuzzer reached (cov: edges,
# ft: features) and leaves the logs, new corpus units and any crashing input
# in build/fuzz/run/<harness>/.
#   tests/fuzz/run.sh [SECONDS_EACH] [HARNESS...]     (default 30 s, all)
# Environment: BEELINE_FUZZ_BUILD (build/fuzz), BEELINE_FUZZ_JOBS (2),
# BEELINE_FUZZ_SEED (1: the same code explores the same way, so that CI is
# repeatable; 0: libFuzzer picks a seed, for open-ended runs).
# A crash's input reruns alone with: build/fuzz/tests/fuzz/<harness> <file>.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-30}
[ $# -gt 0 ] && shift
harnesses=("$@")
[ ${#harnesses[@]} -eq 0 ] && harnesses=(fuzz_image_io fuzz_pfm fuzz_rig fuzz_basalt fuzz_opencv_fisheye fuzz_remap
                                          fuzz_scharr fuzz_sad fuzz_plane_fit)
build=${BEELINE_FUZZ_BUILD:-build/fuzz}
jobs=${BEELINE_FUZZ_JOBS:-2}
out="$build/run"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

one() {
  local name=$1 seconds=$2 build=$3 out=$4
  local dir="$out/$name"
  rm -rf "$dir" && mkdir -p "$dir/corpus" "$dir/artifacts"
  cp tests/fuzz/corpus/"$name"/* "$dir/corpus/"
  local rc=0
  "$build/tests/fuzz/$name" -max_total_time="$seconds" -seed="${BEELINE_FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
    -print_final_stats=1 -artifact_prefix="$dir/artifacts/" "$dir/corpus" >"$dir/log" 2>&1 || rc=$?
  if [ $rc -ne 0 ] || grep -qE "ERROR: (Address|Leak|Undefined)Sanitizer|runtime error:|==ERROR" "$dir/log"; then
    echo "FAIL $name (exit $rc), see $dir/log:" >&2
    grep -E "ERROR|runtime error|fuzz check failed|Test unit written" "$dir/log" | head -5 >&2
    return 1
  fi
  local stats execs cov ft corp
  stats=$(grep -E "^#[0-9]+[[:space:]]+DONE" "$dir/log" | tail -1)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log" | tail -1)
  cov=$(sed -E -n 's/.* cov: ([0-9]+).*/\1/p' <<<"$stats")
  ft=$(sed -E -n 's/.* ft: ([0-9]+).*/\1/p' <<<"$stats")
  corp=$(sed -E -n 's/.* corp: ([0-9]+).*/\1/p' <<<"$stats")
  printf '%-22s %10s %8s %8s %8s\n' "$name" "$execs" "$cov" "$ft" "$corp"
}
export -f one

start=$SECONDS
printf '%-22s %10s %8s %8s %8s\n' harness executions cov ft corpus
status=0
printf '%s\n' "${harnesses[@]}" | xargs -P "$jobs" -I{} bash -c 'one "$@"' _ {} "$seconds" "$build" "$out" || status=1
echo "fuzz: ${#harnesses[@]} harnesses, ${seconds} s each, ${jobs} at a time, $((SECONDS - start)) s in all"
[ $status -eq 0 ] || { echo "fuzz: FAILED" >&2; exit 1; }
