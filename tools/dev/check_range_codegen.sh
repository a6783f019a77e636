#!/usr/bin/env bash
# Compiles range_codegen.cpp at -O2 (the Release flags) and compares, for each pair
# NAME_index / NAME_range, the instructions of the two functions (labels and the
# functions' own names blanked): "identical" when the listings are equal; "same
# instructions" when they are equal as sorted lists with register names blanked too (the
# compiler chose other registers or another block order, nothing else).
#   tools/dev/check_range_codegen.sh        (from the repository root)
set -euo pipefail
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
c++ -std=c++20 -O2 -DNDEBUG -S -o "$tmp/r.s" -Icore/include tools/dev/range_codegen.cpp
body() {  # the instructions of the function whose mangled name contains $1
  awk -v f="$1" '$0 ~ "^_Z[^:]*" f "[^:]*:$" {on=1; next} on && /^\t\.cfi_endproc/ {exit} on' "$tmp/r.s" |
    grep -v '^\s*\.' | sed -E 's/\.L[A-Za-z0-9_]+/L/g; s/'"$1"'_(index|range)/F/g'
}
norm() { sed -E 's/%[a-z0-9]+/R/g; s/^\tj[a-z]+\t/\tJ\t/' | sort; }
status=0
for f in hexes vertices cells; do
  a=$(body "${f}_index"); b=$(body "${f}_range")
  if [ "$a" = "$b" ]; then echo "$f: identical ($(echo "$a" | wc -l) instructions)"
  elif [ "$(echo "$a" | norm)" = "$(echo "$b" | norm)" ]; then
    echo "$f: same instructions ($(echo "$a" | wc -l)), other registers or block order"
  else echo "$f: differs ($(echo "$a" | wc -l) vs $(echo "$b" | wc -l) instructions)"; diff <(echo "$a") <(echo "$b") | head -60 || true; status=1; fi
done
exit $status
