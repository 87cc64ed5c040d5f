#!/usr/bin/env bash
# Builds the libFuzzer targets (one per reader, fuzz/) with clang, ASan and UBSan, and runs
# each for a bounded time from the seed corpus in fuzz/corpus/<reader>/. Exits non-zero
# when a fuzzer finds a crash, a sanitizer report, a leak or a timeout; the input that
# triggered it is left in $BUILD/artifacts/.
#
# Usage: scripts/run-fuzzers.sh [seconds per fuzzer (default 30)] [fuzzer names...]
# Needs: clang and libclang-rt-14-dev (Debian 12), plus the project's build dependencies.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-30}
shift || true
build=${PJ_FUZZ_BUILD_DIR:-$root/build-fuzz}
jobs=${JOBS:-2}
fuzzers=("$@")
if [ ${#fuzzers[@]} -eq 0 ]; then
  fuzzers=()
  for f in "$root"/fuzz/fuzz_*.cpp; do fuzzers+=("$(basename "$f" .cpp)"); done
fi

CC=${CC:-clang} CXX=${CXX:-clang++} cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPOINTJET_BUILD_FUZZERS=ON -DPOINTJET_BUILD_TESTS=OFF -DPOINTJET_BUILD_BENCH=OFF \
  -DPOINTJET_BUILD_TOOLS=OFF -DPOINTJET_BUILD_PEERS=OFF >/dev/null
cmake --build "$build" --target "${fuzzers[@]}" -j"$jobs"

mkdir -p "$build/artifacts"
status=0
for f in "${fuzzers[@]}"; do
  reader=${f#fuzz_}
  corpus="$build/corpus/$reader"   # grows from run to run; the seeds stay untouched
  mkdir -p "$corpus"
  echo "== $f: ${seconds}s"
  if ! "$build/fuzz/$f" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
      -print_final_stats=1 -artifact_prefix="$build/artifacts/$f-" \
      "$corpus" "$root/fuzz/corpus/$reader" 2>"$build/$f.log"; then
    echo "!! $f failed; see $build/$f.log and $build/artifacts/"
    tail -n 40 "$build/$f.log"
    status=1
  else
    grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "$build/$f.log" | tail -n 2 || true
  fi
done
exit $status
