#!/usr/bin/env bash
# The main job on the bundled example: sets up and builds hexdual, then builds a
# terrain-conforming hex grid from the USGS Jacksboro fault DEM, writes it for ParaView,
# and reports its size, quality, dual and conformity. Outputs go to out/.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
hd=build/tools/hexdual
mkdir -p out
dem=tools/examples/jacksboro_fault_dem.asc
echo "== terrain grid from $dem"
$hd grid --dem "$dem" --columns 40x34 --layers 10 -o out/jacksboro.vtu
$hd convert out/jacksboro.vtu out/jacksboro.vtk
echo "== info"
$hd info out/jacksboro.vtu
echo "== quality (scaled Jacobian)"
$hd quality out/jacksboro.vtu
if $hd --help | grep -q "^  dual "; then
  echo "== dual: sheets and chords"
  $hd dual out/jacksboro.vtu | head -n 12
fi
if $hd --help | grep -q "^  check "; then
  echo "== conformity"
  $hd check out/jacksboro.vtu
fi
echo "quickstart: wrote out/jacksboro.vtu and out/jacksboro.vtk (open in ParaView)"
