#!/usr/bin/env bash
# Kernel compilation per neighbourhood size (docs/benchmarks.md, section 6). Wall seconds
# per run of `pointjet denoise CLOUD -k K`:
#   empty-cache  PoCL's cache and pointjet's binary cache both empty (a new account
#                without programs built at install time)
#   warm         again, on the cache the first run filled
#   then-k+7     k + 7 on that warm cache
#   binaries     an empty PoCL cache, with the binaries of `pointjet kernels --build`
#                (what `cmake --install` writes): a new account of an installed pointjet
# then each of denoise, smooth, enhance and jets at the first k, on binaries and an empty
# PoCL cache, and with a warm cache. `kernels --build` itself is timed once.
#
# Usage: bench/compile_times.sh POINTJET CLOUD [k ...]   (default k: 10 25 40 100)
set -euo pipefail
pj=$1
cloud=$2
shift 2
ks=("$@")
[ ${#ks[@]} -gt 0 ] || ks=(10 25 40 100)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
wall() { /usr/bin/time -f "%e" "$@" 2>&1 >/dev/null | tail -1; }
run() { wall "$pj" "${2:-denoise}" "$cloud" -o "$work/out.ply" -q -k "$1"; }

export POCL_CACHE_DIR=$work/pocl-install POINTJET_KERNEL_CACHE=$work/binaries
build=$(wall "$pj" kernels --build -q)
echo "kernels --build ${build}s ($(du -sh "$work/binaries" | cut -f1) of binaries)"

n=0
for k in "${ks[@]}"; do
  n=$((n + 1))
  export POCL_CACHE_DIR=$work/cache-$n POINTJET_KERNEL_CACHE=$work/none-$n
  cold=$(run "$k")
  warm=$(run "$k")
  other=$(run $((k + 7)))
  export POCL_CACHE_DIR=$work/fresh-$n POINTJET_KERNEL_CACHE=$work/binaries
  binaries=$(run "$k")
  echo "k=$k empty-cache ${cold}s warm ${warm}s then-k=$((k + 7)) ${other}s binaries ${binaries}s"
done

for cmd in denoise smooth enhance jets; do
  export POCL_CACHE_DIR=$work/cmd-$cmd POINTJET_KERNEL_CACHE=$work/binaries
  binaries=$(run "${ks[0]}" "$cmd")
  warm=$(run "${ks[0]}" "$cmd")
  echo "$cmd k=${ks[0]} binaries ${binaries}s warm ${warm}s"
done
