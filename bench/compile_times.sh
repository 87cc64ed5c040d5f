#!/usr/bin/env bash
# Kernel compilation per neighbourhood size (docs/benchmarks.md, section 6): for each k,
# `pointjet denoise` of CLOUD with an empty PoCL cache, again (warm), then with k + 7 on
# the warm cache. Wall seconds per run.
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
run() { /usr/bin/time -f "%e" "$pj" denoise "$cloud" -o "$work/out.ply" -q -k "$1" 2>&1 >/dev/null | tail -1; }
for k in "${ks[@]}"; do
  export POCL_CACHE_DIR=$work/cache-$k
  cold=$(run "$k")
  warm=$(run "$k")
  other=$(run $((k + 7)))
  echo "k=$k empty-cache ${cold}s warm ${warm}s then-k=$((k + 7)) ${other}s"
done
