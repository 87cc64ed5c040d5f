#!/usr/bin/env bash
# The main job, on data that needs nothing outside the repository, then on real scans:
#   1. sample a noisy box with sharp edges and corners (a built-in shape), denoise it,
#      and measure both against the exact box: before / after numbers;
#   2. when the Stanford bunny scans are there (../shared/data/stanford-bunny, or the
#      folder given as $1), merge the 10 scans, denoise them, and measure both against
#      the zipper reconstruction bun_zipper.ply.
#
# Every cloud goes through binary PLY (pointjet's default for .ply): text XYZ in and out
# would cost about 1.5 s per million points of parsing and printing (docs/benchmarks.md).
#
# Usage: scripts/demo.sh [BUNNY_DIR]
# Environment: POINTJET (the CLI; default build/tools/pointjet, built first when missing), DEMO_OUT (output folder;
# default build/demo), DEMO_POINTS (box sample size; default 50000), and any pointjet
# option for denoise in DEMO_DENOISE_ARGS (e.g. "--backend cpu").
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
pj=${POINTJET:-$root/build/tools/pointjet}
out=${DEMO_OUT:-$root/build/demo}
points=${DEMO_POINTS:-50000}
read -r -a denoise_args <<< "${DEMO_DENOISE_ARGS:-}"
bunny=${1:-$root/../shared/data/stanford-bunny}

if [ ! -x "$pj" ]; then
  if [ -n "${POINTJET:-}" ]; then
    echo "demo: no pointjet CLI at $pj" >&2
    exit 1
  fi
  echo "== building the pointjet CLI in $root/build"
  cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$root/build" --target pointjet_cli -j "$(nproc)"
fi
mkdir -p "$out"

# One figure from `pointjet eval --json` (one key per line), rounded; "-" when null.
field() {
  local v
  v=$(sed -n "s/^ *\"$1\": *\([^,]*\),*$/\1/p" <<< "$2")
  if [ -z "$v" ] || [ "$v" = null ]; then echo "-"; else printf '%.3g' "$v"; fi
}

header() {
  printf '  %-16s %10s %10s %10s %10s %22s\n' "" "rms" "rms/s_d" "mean/s_d" "max/s_d" "normal err mean/p95"
}
# One row of the before/after table from an eval --json output.
row() {
  printf '  %-16s %10s %10s %10s %10s %14s / %s deg\n' "$1" "$(field rms "$2")" \
    "$(field rms_sd "$2")" "$(field mean_sd "$2")" "$(field max_sd "$2")" \
    "$(field normal_mean_deg "$2")" "$(field normal_p95_deg "$2")"
}

echo "== 1. A noisy box with sharp edges: $points points, noise 0.5 s_d, denoise, eval against the exact box"
"$pj" sample box -n "$points" --noise 0.5 --seed 1 -o "$out/box_noisy.ply"
"$pj" denoise "$out/box_noisy.ply" -o "$out/box_denoised.ply" "${denoise_args[@]}"
before=$("$pj" eval "$out/box_noisy.ply" box --json)
after=$("$pj" eval "$out/box_denoised.ply" box --json)
echo
echo "box (1 across), distance to the exact surface:"
header
row "noisy input" "$before"
row "denoised" "$after"
echo

conf="$bunny/scans/bun.conf"
reference="$bunny/reconstruction/bun_zipper.ply"
if [ -f "$conf" ] && [ -f "$reference" ]; then
  echo "== 2. The Stanford bunny: merge the 10 scans, denoise, eval against bun_zipper.ply"
  "$pj" merge "$conf" -o "$out/bunny_merged.ply"
  "$pj" denoise "$out/bunny_merged.ply" -o "$out/bunny_denoised.ply" "${denoise_args[@]}"
  before=$("$pj" eval "$out/bunny_merged.ply" "$reference" --json)
  after=$("$pj" eval "$out/bunny_denoised.ply" "$reference" --json)
  echo
  echo "bunny (about 0.25 across), distance to the zipper reconstruction:"
  header
  row "merged scans" "$before"
  row "denoised" "$after"
else
  echo "== 2. skipped: no Stanford bunny scans at $bunny (pass their folder as the first argument)"
fi
echo
echo "outputs in $out"
