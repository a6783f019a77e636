#!/usr/bin/env bash
# The main job on the bundled example: sets up and builds hexdual, then builds a
# terrain-conforming geology grid from the USGS Jacksboro fault DEM and refines it:
# one-directionally under the terrain, and three-directionally in a block around the
# highest peak, twice (the thesis's Chapter 4 cases); then the dual, a pillowed block,
# and the template library. Outputs go to out/ (VTU for ParaView).
# It builds only what it and the README's Python line need (the hexdual executable and the
# Python module); tools/test.sh configures build/ the same way and builds the rest.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh hexdual hexdual_python
hd=build/tools/hexdual
mkdir -p out
dem=tools/examples/jacksboro_fault_dem.asc
echo "== 2-refinement of a geology grid (40x34 columns, 10 layers down to 7 km under the lowest point)"
# A deep model like the thesis's Y-Mount one (cells about as tall as wide): flat cells
# make flat templates (docs/limits.md#quality).
$hd grid --dem "$dem" --columns 40x34 --layers 10 --depth 7000 -o out/geology.vtu
echo "-- one-directional: the top two cell layers, under the terrain"
$hd refine out/geology.vtu --region top:2 -o out/geology_top.vtu --binary | sed -n '/^Iteration/,$p'
$hd check out/geology_top.vtu | sed -n 1p
echo "-- three-directional: a block of 4x4x4 cells around the highest peak (column 21,6), two levels"
$hd refine out/geology.vtu --region box:19-22,4-7,6-9 --levels 2 -o out/geology_peak.vtu --binary | sed -n '/^Iteration/,$p'
$hd check out/geology_peak.vtu | sed -n 1p
echo "== terrain grid from $dem"
$hd grid --dem "$dem" --columns 40x34 --layers 10 -o out/jacksboro.vtu
$hd convert out/jacksboro.vtu out/jacksboro.vtk
echo "== info"
$hd info out/jacksboro.vtu
echo "== quality (scaled Jacobian)"
$hd quality out/jacksboro.vtu
echo "== dual: sheets and chords (first lines)"
# (sed, not head: under pipefail a closed pipe would fail the script)
$hd dual out/jacksboro.vtu --export-sheets out/jacksboro_sheets --sheet-format vtk | sed -n 1,12p
echo "== conformity"
$hd check out/jacksboro.vtu
echo "== a sheet inserted by pillowing a 2x2x2 block of cells, then checked"
# ids of cells (i,j,k) with i,j in {10,11} and k in {1,2}: i + 40*(j + 34*k)
cells=$(for k in 1 2; do for j in 10 11; do for i in 10 11; do printf "%d," $((i + 40 * (j + 34 * k))); done; done; done)
$hd pillow out/jacksboro.vtu --cells "${cells%,}" -o out/jacksboro_pillowed.vtu
$hd check out/jacksboro_pillowed.vtu | sed -n 1p
echo "== the pillowed mesh smoothed: scaled Jacobian before and after, then checked"
$hd smooth out/jacksboro_pillowed.vtu -o out/jacksboro_smoothed.vtu
$hd check out/jacksboro_smoothed.vtu | sed -n 1p
echo "== the 2-refinement templates (thesis Figure 3-1) and the Appendix A enumeration"
$hd templates list
$hd templates enumerate | tail -n 17
echo "quickstart: wrote out/geology_top.vtu, out/geology_peak.vtu (cell data level, template, scaled_jacobian), out/jacksboro.vtu, out/jacksboro.vtk, out/jacksboro_pillowed.vtu, out/jacksboro_smoothed.vtu and out/jacksboro_sheets/ (open in ParaView)"
