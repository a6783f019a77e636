#!/usr/bin/env bash
# Reruns the command-line cases of issue 26 ("Hostile input") and prints one row each: the
# case, the exit status, the peak resident memory (GNU time's %M) and the first line of
# what hexdual said. The tests (tests/tools/test_cli_hostile.cpp, tests/python/test_hostile.py,
# tests/core/test_budget_output.cpp) check the same cases; this prints what a user sees.
#
# Usage: tools/dev/hostile_cases.sh [BUILD]   (default build/; needs /usr/bin/time)
set -uo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build}"
hex="$build/tools/hexdual"
[ -x "$hex" ] || { echo "hostile_cases: $hex not built" >&2; exit 2; }
d="$(mktemp -d /tmp/hexdual-hostile.XXXXXX)"
trap 'rm -rf "$d"' EXIT
cd "$d"

row() {  # NAME COMMAND...: runs it, prints status, peak MB and the first output line
  local name="$1"; shift
  /usr/bin/time -f '%M' -o time.txt "$@" > out.txt 2>&1
  local rc=$?
  local kb; kb=$(tail -n 1 time.txt)
  printf '| %s | %s | %s MB | %s |\n' "$name" "$rc" "$((kb / 1024))" \
    "$(grep -v '^Command exited' out.txt | head -n 1 | cut -c1-150 | sed 's/|/\\|/g')"
}

echo "| case | exit | peak RSS | first line |"
echo "|---|---|---|---|"
printf 'ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1e308\n1 2\n3 4\n' > h.asc
row "DEM extent 2 x 1e308 (was SIGSEGV)" "$hex" grid --dem h.asc --columns 2x2 --layers 2 -o d.vtu
printf 'ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1e308 -1e308\n3 4\n' > e.asc
row "DEM elevations +-1e308 (wrote NaN)" "$hex" grid --dem e.asc --columns 2x2 --layers 2 -o e.vtu
row "grid --origin 1e308 --extent 1e308 (wrote inf)" "$hex" grid --box 2x2x2 --origin 1e308,0,0 --extent 1e308,1,1 -o o.vtu
printf 'ncols 1000000\nnrows 200\nxllcorner 0\nyllcorner 0\ncellsize 1\n' > bomb.asc
row "63-byte DEM header (was 1.76 GB)" "$hex" grid --dem bomb.asc --columns 2x2 --layers 2 -o b.vtu
printf 'nodes 100000000\nhexes 1\n' > n.txt
row "24-byte node table (was 2.45 GB)" "$hex" info n.txt
"$hex" grid --box 2x2x2 -o g.msh > /dev/null
for i in $(seq 0 11); do printf '$NodeData\n1\n"v%d"\n1\n0.0\n3\n0\n1024\n0\n$EndNodeData\n' "$i" >> g.msh; done
row "Gmsh, 12 views of 1024 components, 0 rows (was 10 GB)" "$hex" --max-memory 1M info g.msh
python3 - <<'EOF'
zeros = "0 " * 30000
open("p.vtu", "w").write('<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0">\n'
    '<UnstructuredGrid><Piece NumberOfPoints="100000000" NumberOfCells="1">\n<Points>'
    '<DataArray type="Float64" NumberOfComponents="3" format="ascii">' + zeros + "x" * 40000 +
    "</DataArray></Points></Piece></UnstructuredGrid></VTKFile>\n")
EOF
row "100 kB ASCII VTU declaring 1e8 points (was 2.35 GB)" "$hex" info p.vtu
row "refine --grid 2x2x2 top:1 --levels 12 (was bad_alloc)" "$hex" refine --grid 2x2x2 --region top:1 --levels 12 -o r.vtu
row "refine --grid 216^3 top:1 --levels 5 (was bad_alloc)" "$hex" refine --grid 216x216x216 --region top:1 --levels 5 -o r.vtu
printf 'ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 5 6\n7 8 9\n' > ok.asc
row "grid --dem --columns 20000x20000 (was bad_alloc)" "$hex" grid --dem ok.asc --columns 20000x20000 --layers 2 -o c.vtu
row "grid --box 2000x2000x1000 (was bad_alloc)" "$hex" grid --box 2000x2000x1000 -o x.vtu
"$hex" grid --box 2x2x2 --extent 1,1,1 -o cube.vtu > /dev/null
row "check-template --block 100000,100000,100000 (was bad_alloc)" "$hex" check-template cube.vtu --block 100000,100000,100000
row "info /dev/zero --format vtk (read until OOM)" "$hex" info /dev/zero --format vtk
row "check-template --block 4294967297,1,1 (ran as 1,1,1)" "$hex" check-template cube.vtu --block 4294967297,1,1
"$hex" grid --box 2x2x2 -o target.vtu > /dev/null; ln -sf target.vtu link.vtu
row "-o onto a symlink (replaced it)" "$hex" grid --box 3x3x3 -o link.vtu
printf '     symlink kept: %s, target written: %s\n' "$([ -L link.vtu ] && echo yes || echo NO)" "$(grep -c 'NumberOfCells="27"' target.vtu)"
mkfifo f.vtu; (cat f.vtu > fifo_out.txt &)
row "-o onto a FIFO (replaced it)" "$hex" grid --box 2x2x2 -o f.vtu
sleep 0.2; printf '     FIFO kept: %s, bytes through it: %s\n' "$([ -p f.vtu ] && echo yes || echo NO)" "$(wc -c < fifo_out.txt)"
timeout -s INT 0.3 "$hex" grid --box 150x150x150 -o big.vtu > /dev/null 2>&1
printf '| Ctrl-C during a 3.4 M hex write (left OUT.tmp-PID-N) | %s | | temporary files left: %s |\n' "$?" "$(ls -A | grep -c 'tmp-')"
row "pillow --shrink '' (was vector::_M_range_check)" "$hex" pillow cube.vtu --cells 0 --shrink '' -o p.vtu
row "refine --region 'box:0-1\\n' (newline quoted raw)" "$hex" refine --grid 2x2x2 --region $'box:0-1\n' -o r.vtu
row "bad --format (exited 1, not 2)" "$hex" convert cube.vtu out.xyz --format nosuch
row "unknown extension (exited 1, not 2)" "$hex" convert cube.vtu out.xyz
row "empty -o (exited 1, not 2)" "$hex" grid --box 2x2x2 -o ''
row "field:ijk, 3 components (used the first)" "$hex" refine cube.vtu --region field:ijk -o r.vtu
PYTHONPATH="$build/python" /usr/bin/python3 -c "
import hexdual, numpy as np
m = hexdual.grid_box(1, 1, 1)
m.set_cell_data('a b', np.array([1.0])); m.set_cell_data('a%20b', np.array([2.0]))
hexdual.write(m, 'names.vtu')"
row "convert: names colliding in VTK legacy (silent loss)" "$hex" convert names.vtu names_out.vtk
row "convert --strict: the same (refused)" "$hex" convert names.vtu names_strict.vtk --strict
row "refine --plan --levels 3 (planned level 1 only)" "$hex" refine --grid 4x4x4 --region top:1 --levels 3 --plan
