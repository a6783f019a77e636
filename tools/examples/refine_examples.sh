#!/usr/bin/env bash
# The thesis's Chapter 4 kinds of 2-refinement on the bundled DEM (its Y-Mount model is not
# available; the Jacksboro fault DEM stands in, with the thesis's cell counts), each over
# three levels, writing VTU for ParaView (cell data level, template, scaled_jacobian) and
# printing the thesis-style table per iteration:
#   4.1 one-directional: 20x12x4 columns/layers (Table 4-1's 960 cells), under the terrain;
#       the model reaches 8 km under the lowest point, the others about as deep as wide (cells
#       near cubes)
#   4.2 two-directional: 18x15x12 (Table 4-2's 3,240 cells), a 4x4 column through the grid
#   4.4 three-directional: 16x16x12 (Table 4-4's 3,072 cells), a 4x4x4 block under the
#       highest peak (column 8,3)
#   4.3 two-concave, one level each (concave zones are refined as they are, with the
#       two-concave template along their concave edges): the top two layers and both
#       x sides (18x15x12, "the top and sides" of Section 4.3), and the top two layers with
#       a wall through the grid (16x16x12, a T)
#   E-1 three-concave: a 6x6x6 box under the terrain minus its far 4x4x4 octant (16x16x12),
#       the three-concave template in the notch, smoothed
#   longer legs: the 8x8x8 box minus its far 6x6x6 octant (the template's legs repeated),
#       and an L prism that ends inside the grid at both ends (the template's arm along its
#       concave edge), both smoothed
# Run from the repository after tools/setup.sh:  tools/examples/refine_examples.sh [OUTDIR]
set -euo pipefail
cd "$(dirname "$0")/../.."
hd=build/tools/hexdual
out="${1:-out/examples}"
mkdir -p "$out"
dem=tools/examples/jacksboro_fault_dem.asc
run() {
  local name=$1
  shift
  echo "== $name"
  $hd refine "$@" -o "$out/$name.vtu" --binary | sed -n '/^Iteration/,$p'
  $hd check "$out/$name.vtu" | sed -n 1p
}
run one_directional --dem "$dem" --columns 20x12 --layers 4 --depth 8000 --region top:1 --levels 3
run two_directional --dem "$dem" --columns 18x15 --layers 12 --depth 19000 --region box:7-10,6-9,0-11 --levels 3
run three_directional --dem "$dem" --columns 16x16 --layers 12 --depth 22000 --region box:6-9,1-4,8-11 --levels 3
run two_concave_top_and_sides --dem "$dem" --columns 18x15 --layers 12 --depth 19000 --region top:2 \
  --region box:0-1,0-14,0-11 --region box:16-17,0-14,0-11
run two_concave_t --dem "$dem" --columns 16x16 --layers 12 --depth 22000 --region top:2 --region box:6-9,0-15,0-11
run three_concave_notch --dem "$dem" --columns 16x16 --layers 12 --depth 22000 --region box:2-7,2-7,2-3 \
  --region box:2-3,2-7,4-7 --region box:4-7,2-3,4-7 --smooth
run three_concave_long_legs --dem "$dem" --columns 16x16 --layers 12 --depth 22000 --region box:2-9,2-9,2-3 \
  --region box:2-3,2-9,4-9 --region box:4-9,2-3,4-9 --smooth
run concave_l_inside --dem "$dem" --columns 16x16 --layers 12 --depth 22000 --region box:2-7,2-3,4-9 \
  --region box:2-3,4-7,4-9 --smooth

