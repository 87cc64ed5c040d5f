#!/usr/bin/env bash
# Issue 4's GPU run, prepared for a lent device machine (NVIDIA driver, no package
# registry, nothing outside reachable). Two steps:
#
#   here:   bash scripts/gpu-check.sh pack [BUILD_DIR]
#           copies into gpu-kit/ (ignored by git; carry it) the OpenCL validation tests and
#           bench_backends from BUILD_DIR (default build), the ocl-icd loader and the
#           libraries they link, a vendors file naming NVIDIA's libnvidia-opencl.so.1, and
#           the meshes and one bunny scan the tests and the benchmark read.
#   there:  bash scripts/gpu-check.sh run      (device tool: carry gpu-kit, OUT set)
#           points the loader at the driver, runs every OpenCL test on the GPU (the
#           reference path runs on the device machine's CPUs) and the per-stage benchmark,
#           and writes the logs to $OUT.
#
# Nothing in the build or the tests depends on this script or on a GPU.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
kit=$root/gpu-kit

case "${1:-}" in
  pack)
    build=$(cd "${2:-$root/build}" && pwd)
    rm -rf "$kit" && mkdir -p "$kit/bin" "$kit/lib" "$kit/vendors" "$kit/data/meshes" \
      "$kit/data/stanford-bunny/scans"
    cp "$build"/tests/test_opencl_* "$kit/bin/" 2>/dev/null || true
    rm -f "$kit"/bin/*.cmake
    cp "$build/bench/bench_backends" "$kit/bin/"
    # The loader and the Debian libraries the binaries link (not glibc / libstdc++).
    for lib in $(ldd "$kit"/bin/* | awk '/=>/ {print $3}' | sort -u); do
      case "$(basename "$lib")" in
        libc.so*|libm.so*|libgcc_s.so*|libstdc++.so*|ld-linux*) ;;
        *) cp -L "$lib" "$kit/lib/" ;;
      esac
    done
    cp -L /usr/lib/x86_64-linux-gnu/libstdc++.so.6 "$kit/lib/"  # the device's may be older
    echo libnvidia-opencl.so.1 > "$kit/vendors/nvidia.icd"
    cp "$root/../shared/data/meshes/"*.off "$kit/data/meshes/"
    cp "$root/../shared/data/stanford-bunny/scans/bun045.ply" "$kit/data/stanford-bunny/scans/"
    echo "$(cd "$root/../shared/data" && pwd)" > "$kit/data-dir"  # where the binaries look
    du -sh "$kit"
    ;;
  run)
    out=${OUT:-$root/out}
    mkdir -p "$out"
    # The binaries look for ../shared/data at the path they were built with.
    data_dir=$(cat "$kit/data-dir")
    if [ ! -d "$data_dir" ]; then mkdir -p "$(dirname "$data_dir")" && ln -s "$kit/data" "$data_dir"; fi
    export LD_LIBRARY_PATH=$kit/lib OCL_ICD_VENDORS=$kit/vendors POINTJET_OPENCL_DEVICE=gpu
    nvidia-smi -L > "$out/gpu.txt" 2>&1 || true
    ls /usr/lib/x86_64-linux-gnu/libnvidia-opencl* /usr/local/nvidia/lib64/libnvidia-opencl* \
      >> "$out/gpu.txt" 2>&1 || true
    status=0
    for t in "$kit"/bin/test_opencl_*; do
      "$t" --gtest_brief=1 >> "$out/tests.log" 2>&1 || status=1
    done
    "$kit/bin/bench_backends" > "$out/bench.log" 2>&1 || status=1
    grep -E "PASSED|FAILED|MEASURED.*(within|fraction)" "$out/tests.log" | tail -40
    grep -E "BM_|kernel build" "$out/bench.log" || tail -20 "$out/bench.log"
    exit $status
    ;;
  *)
    sed -n 2,14p "$0"
    exit 2
    ;;
esac
