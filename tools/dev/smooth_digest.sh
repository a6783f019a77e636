#!/usr/bin/env bash
# Digests of what the smoother produces, for comparing two builds bit for bit (a speed-up of
# core/src/smooth.cpp must leave every line the same):
#   tools/dev/smooth_digest.sh [--quick] [BUILD]        (BUILD: default build/)
#   diff <(tools/dev/smooth_digest.sh OLD_BUILD) <(tools/dev/smooth_digest.sh build)
# Prints BUILD/tools/smooth_digest's lines (the benchmark's cases, the property test's 300
# tangled meshes, a terrain grid, each option once: tools/bench/smooth_digest.cpp), then the
# MD5 of the mesh written by each documented command that smooths: the quick start's pillowed
# block (docs/guide/quickstart.md), the --smooth rows of docs/guide/refinement.md (the
# concave cases and the baselines' box) and docs/thesis.md's Table E-1. --quick: the small
# digest cases and the quick start's command only. Run from anywhere; writes only to a
# temporary folder. About 3 minutes on one idle core (--quick: 15 s).
set -euo pipefail
cd "$(dirname "$0")/../.."
quick=""
if [ "${1:-}" = "--quick" ]; then quick=--quick; shift; fi
build="${1:-build}"
hd="$build/tools/hexdual"
for exe in "$hd" "$build/tools/smooth_digest"; do
  [ -x "$exe" ] || { echo "smooth_digest.sh: $exe not built" >&2; exit 1; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/tools/smooth_digest" $quick
dem=tools/examples/jacksboro_fault_dem.asc
digest() {  # name, then the command (its output: $work/o.vtu)
  local name=$1
  shift
  rm -f "$work/o.vtu"
  "$@" >/dev/null 2>&1 || true  # an invalid result exits 3 with its file written: still a digest
  if [ -f "$work/o.vtu" ]; then
    printf '%-34s %s\n' "$name" "$(md5sum < "$work/o.vtu" | cut -c1-32)"
  else
    printf '%-34s %s\n' "$name" "no output"
  fi
}
# The quick start's pillowed block (tools/quickstart.sh).
"$hd" grid --dem "$dem" --columns 40x34 --layers 10 -o "$work/terrain.vtu" >/dev/null
cells=""
for k in 1 2; do for j in 10 11; do for i in 10 11; do cells+="$((i + 40 * (j + 34 * k))),"; done; done; done
"$hd" pillow "$work/terrain.vtu" --cells "${cells%,}" -o "$work/pillowed.vtu" >/dev/null
digest "quickstart smooth" "$hd" smooth "$work/pillowed.vtu" -o "$work/o.vtu"
[ -n "$quick" ] && exit 0
digest "quickstart smooth --threads 1" "$hd" smooth "$work/pillowed.vtu" --threads 1 -o "$work/o.vtu"
# docs/guide/refinement.md: the concave table's --smooth rows (tools/examples/refine_examples.sh).
dem18="--dem $dem --columns 18x15 --layers 12 --depth 19000"
dem16="--dem $dem --columns 16x16 --layers 12 --depth 22000"
digest "refine top and sides" "$hd" refine $dem18 --region top:2 --region box:0-1,0-14,0-11 \
  --region box:16-17,0-14,0-11 --smooth -o "$work/o.vtu"
digest "refine T" "$hd" refine $dem16 --region top:2 --region box:6-9,0-15,0-11 --smooth -o "$work/o.vtu"
digest "refine notch" "$hd" refine $dem16 --region box:2-7,2-7,2-3 --region box:2-3,2-7,4-7 \
  --region box:4-7,2-3,4-7 --smooth -o "$work/o.vtu"
digest "refine long legs" "$hd" refine $dem16 --region box:2-9,2-9,2-3 --region box:2-3,2-9,4-9 \
  --region box:4-9,2-3,4-9 --smooth -o "$work/o.vtu"
digest "refine L inside" "$hd" refine $dem16 --region box:2-7,2-3,4-9 --region box:2-3,4-7,4-9 --smooth \
  -o "$work/o.vtu"
digest "refine 10^3 L" "$hd" refine --grid 10x10x10 --region box:2-7,2-3,2-7 --region box:2-3,4-7,2-7 --smooth \
  -o "$work/o.vtu"
digest "refine T 12x10x12" "$hd" refine --grid 12x10x12 --region box:2-9,2-3,3-8 --region box:6-7,4-7,3-8 --smooth \
  -o "$work/o.vtu"
digest "refine cross" "$hd" refine --grid 14x14x10 --region box:2-11,6-7,2-5 --region box:6-7,2-11,2-5 --smooth \
  -o "$work/o.vtu"
digest "refine 12^3 legs" "$hd" refine --grid 12x12x12 --region box:0-7,0-7,0-1 --region box:0-1,0-7,2-7 \
  --region box:2-7,0-1,2-7 --smooth -o "$work/o.vtu"
# The baselines' box.
for m in 2-refinement 3-refinement pillow1 pillow2; do
  digest "refine box $m" "$hd" refine --grid 12x12x12 --region box:4-7,4-7,4-7 --method "$m" --smooth -o "$work/o.vtu"
done
digest "refine peak frozen" "$hd" refine --dem "$dem" --columns 40x34 --layers 10 --depth 7000 --region box:19-22,4-7,6-9 --levels 2 \
  --smooth --freeze-unrefined -o "$work/o.vtu"
# docs/thesis.md, Table E-1.
R="--region box:0-5,0-5,0-1 --region box:0-1,0-5,2-5 --region box:2-5,0-1,2-5"
for m in pillow1 pillow2; do digest "E-1 $m" "$hd" refine --grid 8x8x8 $R --method "$m" --smooth -o "$work/o.vtu"; done
digest "E-1 templates xyz" "$hd" refine --grid 8x8x8 $R --order xyz --smooth -o "$work/o.vtu"
digest "E-1 templates" "$hd" refine --grid 8x8x8 $R --smooth -o "$work/o.vtu"
