#!/usr/bin/env bash
# The libFuzzer harnesses of tests/fuzz: builds them with clang (coverage instrumentation,
# AddressSanitizer, UndefinedBehaviorSanitizer; every project target but FUSION_FUZZ_PLAIN's) and runs each
# for a bounded time from its committed corpus (tests/fuzz/corpus/<name>/, read only: new inputs
# go to the build folder). A crash, a sanitizer report, an uncaught exception, a run past 10 s on
# one input or past 2 GB is a finding: its input is kept under <build>/findings/<target>/ and the
# script exits 1. It prints the executions and the findings of each target.
#
#   tests/fuzz/run.sh [SECONDS_PER_TARGET] [TARGET...]    (default: 30 s, every target)
#
# Environment: FUZZ_BUILD_DIR (default ./build-fuzz), JOBS (default: number of cores). Needs
# clang and libFuzzer (Debian: clang, libclang-rt-14-dev or libfuzzer-14-dev).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
secs=${1:-30}
[ $# -gt 0 ] && shift
build=${FUZZ_BUILD_DIR:-$here/build-fuzz}
jobs=${JOBS:-$(nproc)}
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(fuzz_launch fuzz_scenario fuzz_table fuzz_rinex fuzz_wire fuzz_mcap fuzz_receivers)

if ! command -v clang++ >/dev/null; then
  echo "SKIP: clang++ is not installed (Debian: clang, libfuzzer-14-dev)"
  exit 77
fi
if ! echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, long) { return 0; }' |
  clang++ -x c++ -fsanitize=fuzzer - -o /tmp/fuzz-probe-$$ 2>/dev/null; then
  echo "SKIP: clang++ cannot link libFuzzer here (Debian: libfuzzer-14-dev)"
  exit 77
fi
rm -f /tmp/fuzz-probe-$$
echo "[fuzz] building ${targets[*]} with clang in $build"
cmake -S "$here" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=None \
  -DFUSION_FUZZ=ON -DFUSION_BUILD_TESTS=OFF -DFUSION_BUILD_EXAMPLES=OFF \
  -DFUSION_BUILD_BENCHMARKS=OFF -DFUSION_WERROR=OFF >/dev/null
cmake --build "$build" -j "$jobs" --target "${targets[@]}"

failed=0
summary=()
for t in "${targets[@]}"; do
  seeds=$here/tests/fuzz/corpus/${t#fuzz_}
  work=$build/corpus/$t
  findings=$build/findings/$t
  mkdir -p "$work" "$findings"
  args=(-max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024
        -print_final_stats=1 -artifact_prefix="$findings/")
  [ -f "$here/tests/fuzz/$t.dict" ] && args+=(-dict="$here/tests/fuzz/$t.dict")
  log=$build/$t.log
  echo "[fuzz] $t: ${secs} s from $(find "$seeds" -type f | wc -l) seed(s)"
  set +e
  (cd "$build" && ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$build/bin/$t" "${args[@]}" "$work" "$seeds" >"$log" 2>&1)
  rc=$?
  set -e
  execs=$(awk '/^stat::number_of_executed_units:/ {print $2}' "$log" | tail -1)
  units=$(awk '/^stat::new_units_added:/ {print $2}' "$log" | tail -1)
  found=$(find "$findings" -type f | wc -l)
  summary+=("$(printf '%-14s %10s executions %6s new inputs %3s finding(s)' "$t" "${execs:-?}" \
    "${units:-?}" "$found")")
  if [ $rc -ne 0 ] || [ "$found" -gt 0 ]; then
    failed=1
    echo "[fuzz] $t FAILED (exit $rc): findings in $findings; its log $log:" >&2
    grep -E -m 20 'ERROR|runtime error|SUMMARY|uncaught|deadly|Test unit written' "$log" >&2 || tail -20 "$log" >&2
  fi
done
echo "[fuzz] ${secs} s per target:"
printf '  %s\n' "${summary[@]}"
exit $failed
