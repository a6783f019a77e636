#!/usr/bin/env bash
# Pillows every 2x2x2 block of cells of the quick start's terrain grid (the bundled DEM,
# 40x34x10) and smooths each block that comes out with inverted hexes, through the CLI,
# as docs/limits.md#pillowing reports it. (Since pillow mends the hexes its placement
# leaves invalid, none should: a line here is a block the local repair missed, written
# with --allow-invalid.) One line per such block:
#   i j k  inverted-before min-before  inverted-after min-after  ave-before ave-after
# (i, j, k: the block's lowest cell), then a summary. The whole grid (k0 = 0, k1 = 8)
# takes about an hour on the project's machine; give a range of k to sample it.
#   tools/bench/terrain_blocks.sh [K0 K1]      (needs build/tools/hexdual)
set -euo pipefail
cd "$(dirname "$0")/../.."
hd=build/tools/hexdual
k0=${1:-0}
k1=${2:-8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
$hd grid --dem tools/examples/jacksboro_fault_dem.asc --columns 40x34 --layers 10 -o "$work/t.vtu" >/dev/null
# The number after the first "key": of a one-line JSON text.
num() { awk -v k="\"$2\":" '{ i = index($0, k); if (i) { s = substr($0, i + length(k)); match(s, /^[-0-9.e+]*/); print substr(s, 1, RLENGTH) } }' <<<"$1"; }
blocks=0 bad=0 untangled=0 worst=1
for ((k = k0; k <= k1; ++k)); do
  for ((j = 0; j < 33; ++j)); do
    for ((i = 0; i < 39; ++i)); do
      cells=""
      for c in $k $((k + 1)); do for b in $j $((j + 1)); do for a in $i $((i + 1)); do
        cells+="$((a + 40 * (b + 34 * c))),"
      done; done; done
      blocks=$((blocks + 1))
      # Exit 3: written with invalid hexes (--allow-invalid); anything else but 0 stops here.
      $hd pillow "$work/t.vtu" --cells "${cells%,}" --allow-invalid -o "$work/p.vtu" >/dev/null || [ $? = 3 ]
      q=$($hd quality "$work/p.vtu" --json)
      [ "$(num "$q" inverted)" = 0 ] && continue
      bad=$((bad + 1))
      s=$($hd smooth "$work/p.vtu" -o "$work/s.vtu" --json)
      before=${s#*\"before\":}; before=${before%%\}*}   # the object "before" alone
      after=${s#*\"after\":}; after=${after%%\}*}
      ia=$(num "$after" inverted); ma=$(num "$after" min)
      [ "$ia" = 0 ] && untangled=$((untangled + 1))
      worst=$(awk -v a="$ma" -v w="$worst" 'BEGIN { print (a < w) ? a : w }')
      printf '%d %d %d  %s %.4f  %s %.4f  %.4f %.4f\n' "$i" "$j" "$k" "$(num "$before" inverted)" "$(num "$before" min)" \
        "$ia" "$ma" "$(num "$before" ave)" "$(num "$after" ave)"
    done
  done
done
echo "blocks $blocks, with inverted hexes after pillowing $bad, untangled by smoothing $untangled, worst min after smoothing $worst"
