#!/usr/bin/env bash
# Runs pointjet's GPU checks on a machine with a GPU and its vendor's OpenCL driver
# (an ICD file under /etc/OpenCL/vendors, e.g. NVIDIA's nvidia.icd):
#
#   1. configures and builds a Release tree (BUILD_DIR, default build-gpu);
#   2. lists the OpenCL platforms and devices, and stops if none is a GPU;
#   3. runs the whole test suite: the OpenCL backend picks the first GPU by default, so
#      every OpenCL test (each compares the float kernels with the double-precision
#      reference path on the same input) runs on the GPU, the reference tests on the CPUs;
#   4. runs one `denoise` through the CLI on the GPU, which prints the device it ran on;
#   5. runs bench_backends: reference path against OpenCL, per stage and per preset.
#
# Usage: bash scripts/gpu-check.sh [BUILD_DIR]
# Needs the packages of scripts/install-deps.sh. Logs are written to BUILD_DIR/gpu-check/
# and summarised on stdout. Exits non-zero when there is no GPU or a check fails.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-gpu}
logs=$build/gpu-check
jobs=$(nproc)

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPOINTJET_BUILD_PEERS=OFF >/dev/null
cmake --build "$build" -j"$jobs"
mkdir -p "$logs"

echo "== OpenCL devices"
clinfo -l | tee "$logs/devices.txt"
if ! clinfo | grep -q "Device Type.*GPU"; then
  echo "no OpenCL GPU device found: is the vendor's ICD installed (ls /etc/OpenCL/vendors)?"
  exit 1
fi

status=0
echo "== test suite (log: $logs/tests.log)"
if ! ctest --test-dir "$build" --output-on-failure -j"$jobs" >"$logs/tests.log" 2>&1; then
  status=1
fi
grep -E "tests passed|tests failed|\(Failed\)|\(Timeout\)|\(SEGFAULT\)" "$logs/tests.log" || true

echo "== denoise on the GPU through the CLI"
cli=$build/tools/pointjet
"$cli" sample sphere -n 200000 --noise 0.5 -o "$logs/sphere.ply" -q
if ! "$cli" denoise "$logs/sphere.ply" -o "$logs/sphere-denoised.ply" --backend opencl \
    --opencl-device gpu | tee "$logs/denoise.txt"; then
  status=1
fi

echo "== bench_backends (log: $logs/bench.log)"
if ! "$build/bench/bench_backends" >"$logs/bench.log" 2>&1; then
  status=1
fi
grep -E "^BM_|kernel build" "$logs/bench.log" || tail -n 20 "$logs/bench.log"
exit $status
