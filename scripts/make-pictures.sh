#!/usr/bin/env bash
# The README's before / after pictures (docs/pictures/), made with `pointjet render`:
#   1. the noisy box (a built-in shape: 50,000 samples, noise 0.5 s_d) and its denoised
#      copy, coloured by the distance to the exact box and by jet quality;
#   2. when the Stanford bunny scans are there (../shared/data/stanford-bunny, or the
#      folder given as $1), the 10 merged scans and their denoised copy, coloured by the
#      distance to bun_zipper.ply and by jet quality.
# Before and after share one colour range and one s_d (the one `pointjet eval` divides
# by), so that their colours compare. The input's quality comes from `pointjet jets`.
# It builds nothing: build the CLI first (cmake --build build --target pointjet_cli).
#
# Usage: scripts/make-pictures.sh [BUNNY_DIR]
# Environment: POINTJET (the CLI; default build/tools/pointjet), PICTURES_OUT (the
# pictures; default docs/pictures), PICTURES_WORK (the clouds; default build/pictures),
# PICTURES_SIZE (default 640x480), and pointjet options for denoise and jets in
# PICTURES_ARGS (e.g. "--backend cpu").
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
pj=${POINTJET:-$root/build/tools/pointjet}
out=${PICTURES_OUT:-$root/docs/pictures}
work=${PICTURES_WORK:-$root/build/pictures}
size=${PICTURES_SIZE:-640x480}
read -r -a args <<< "${PICTURES_ARGS:-}"
bunny=${1:-$root/../shared/data/stanford-bunny}

if [ ! -x "$pj" ]; then
  echo "make-pictures: no pointjet CLI at $pj (build it: cmake --build build --target pointjet_cli)" >&2
  exit 1
fi
mkdir -p "$out" "$work"

# The s_d that `pointjet eval` reports for a cloud against a reference.
eval_sd() {
  "$pj" eval "$1" "$2" --json -q | sed -n 's/^ *"sd": *\([^,]*\),*$/\1/p'
}

# pictures NAME INPUT OUTPUT REFERENCE ERROR_MAX VIEW
pictures() {
  local name=$1 before=$2 after=$3 reference=$4 error_max=$5 view=$6
  local sd
  sd=$(eval_sd "$before" "$reference")
  echo "== $name: error in units of s_d = $sd (eval's, of the reference), range 0..$error_max"
  "$pj" jets "$before" -o "$work/${name}_before_jets.ply" -q "${args[@]}"
  for stage in before after; do
    local cloud=$before
    [ "$stage" = after ] && cloud=$after
    "$pj" render "$cloud" -o "$out/${name}_${stage}_error.png" --color error \
      --reference "$reference" --sd "$sd" --range "0,$error_max" --view "$view" --size "$size" -q
    local jets=$work/${name}_before_jets.ply
    [ "$stage" = after ] && jets=$after  # denoise writes the jets of its last pass
    "$pj" render "$jets" -o "$out/${name}_${stage}_quality.png" --color quality --range 0,1 \
      --view "$view" --size "$size" -q
  done
}

echo "== 1. the noisy box: sample, denoise"
"$pj" sample box -n 50000 --noise 0.5 --seed 1 -o "$work/box_noisy.ply" -q
"$pj" denoise "$work/box_noisy.ply" -o "$work/box_denoised.ply" -q "${args[@]}"
pictures box "$work/box_noisy.ply" "$work/box_denoised.ply" box 1.5 iso

conf="$bunny/scans/bun.conf"
reference="$bunny/reconstruction/bun_zipper.ply"
if [ -f "$conf" ] && [ -f "$reference" ]; then
  echo "== 2. the Stanford bunny: merge the 10 scans, denoise"
  "$pj" merge "$conf" -o "$work/bunny_merged.ply" -q
  "$pj" denoise "$work/bunny_merged.ply" -o "$work/bunny_denoised.ply" -q "${args[@]}"
  pictures bunny "$work/bunny_merged.ply" "$work/bunny_denoised.ply" "$reference" 3 front
else
  echo "== 2. skipped: no Stanford bunny scans at $bunny (pass their folder as the first argument)"
fi
ls -l "$out"/*.png
