#!/usr/bin/env bash
# A byte-for-byte output corpus of the hexdual CLI: runs a list of named cases (the docs'
# examples on the bundled examples and tests/data meshes: info, quality, check, dual
# --json, convert to every format in ASCII and --binary, the sheet operations, smooth,
# templates list/export/complete, check-template, grid, refine) and writes, per case,
# its stdout, stderr and exit status (CASE.out, CASE.err, CASE.rc) and the files it wrote,
# then MANIFEST: the sha256 of every file, sorted. Two builds give the same outputs when
# their manifests are equal (diff them: a line names the case that differs).
#
#   tools/dev/output_corpus.sh HEXDUAL OUTDIR     e.g. build/tools/hexdual /tmp/corpus-after
#
# Timing fields are left out of the comparison: the "seconds" object of every refine
# --json level ({"plan","instantiate","check"}) is replaced by "seconds":{} before hashing
# (the only wall-clock numbers the CLI prints). Run from the repository root. Uses
# --quiet so that no progress line reaches stderr.
set -uo pipefail
hd=$(realpath "$1")
out=$2
root=$(pwd)
rm -rf "$out"
mkdir -p "$out/files"
ex=$root/tools/examples
data=$root/tests/data
dem=$ex/jacksboro_fault_dem.asc
three=$ex/thesis-three-concave-template.txt
two=$ex/thesis-two-concave-template.txt
ell=$data/published/ellipsoid.mesh
bone=$data/published/bone_octree.vtk
f=$out/files

# run NAME ARGS...: one case, from $f (so relative outputs land there).
run() {
  local name=$1
  shift
  (cd "$f" && "$hd" --quiet "$@" >"$out/$name.out" 2>"$out/$name.err"; echo $? >"$out/$name.rc")
}

# Inputs made by the CLI itself.
run grid_box grid --box 4x4x4 -o box.vtu --json
run grid_box_text grid --box 3x2x2 --extent 3,2,1 -o box2.vtk
run grid_dem grid --dem "$dem" --columns 40x34 --layers 10 -o dem.vtu --json
run grid_dem_quality grid --dem "$dem" --columns 20x17 --layers 5 --quality -o dem_small.vtu
run grid_spacing grid --box 6x6x6 --spacing 0.5,0.5,0.5 --origin 1,2,3 -o g6.vtu

# Readers and reports on the bundled and published meshes.
for m in box.vtu dem.vtu "$ell" "$bone" "$three" "$two" "$data/io/two_hex.ovm" "$data/io/two_hex_41.msh" \
         "$data/io/two_hex_22.msh" "$data/io/two_hex.mesh" "$data/io/two_hex_51.vtk" "$data/io/vtk91_appended_zlib.vtu" \
         "$data/io/face_used_three_times.vtu"; do
  n=$(basename "$m" | tr '.' '_')
  run "info_$n" info "$m" --json
  run "info_text_$n" info "$m"
  run "quality_$n" quality "$m" --json --histogram --bins 10
  run "quality_text_$n" quality "$m" --histogram
  run "check_$n" check "$m" --json
  run "check_text_$n" check "$m"
  run "dual_$n" dual "$m" --json
  run "dual_text_$n" dual "$m"
done
run info_format info box.vtu --format vtu --json
run quality_out quality "$ell" -o ell_quality.vtu --json
run dual_export dual box.vtu --export-sheets sheets_obj --sheet-format obj
run dual_export_vtk dual "$bone" --export-sheets sheets_vtk --sheet-format vtk --json

# convert: every format, ASCII and binary.
for fmt in vtk vtu mesh msh2 msh4 ovm; do
  run "convert_$fmt" convert "$ell" "ell_conv_$fmt.out" --format "$fmt"
  run "convert_${fmt}_binary" convert "$ell" "ell_conv_${fmt}_bin.out" --format "$fmt" --binary
done
run convert_vtu_compress convert dem.vtu dem_z.vtu --binary --compress
run convert_vtk42 convert box.vtu box42.vtk --vtk-version 4.2
run convert_vtk51_bin convert box.vtu box51.vtk --vtk-version 5.1 --binary
run convert_vtu_inline convert box.vtu box_inline.vtu --vtu-inline
run convert_vtu_base64 convert box.vtu box_b64.vtu --vtu-base64
run convert_in_format convert "$data/io/two_hex.ovm" two_hex_from_ovm.msh --in-format ovm
run convert_stdout convert box.vtu - --format vtk

# Sheet operations and smoothing.
run pillow pillow g6.vtu --cells 86,87,92,93,122,123,128,129 -o pillow.vtu --json
run pillow_text pillow g6.vtu --cells 86,87,92,93,122,123,128,129 -o pillow_t.vtk
run pillow_smooth pillow g6.vtu --cells 0,1,6,7 --domain-boundary --smooth --iterations 3 -o pillow_s.vtu --json
run pillow_ell pillow "$ell" --cells 0,1,2,3,4,5,6,7,8,9 -o pillow_ell.vtu --json
run pillow_ell_allow pillow "$ell" --cells 0,1,2,3,4,5,6,7,8,9 -o pillow_ell_a.vtu --allow-invalid --json
run pillow_ell_smooth pillow "$ell" --cells 0,1,2,3,4,5,6,7,8,9 --smooth -o pillow_ell_s.vtu
run dice dice box.vtu --sheet 3 -o dice.vtu --json
run dice_text dice box.vtu --sheet 0 -o dice_t.vtu
run extract extract-sheet box.vtu --sheet 5 -o extract.vtu --json
run extract_text extract-sheet box.vtu --sheet 5 -o extract_t.vtu
run collapse collapse-chord box.vtu --chord 7 -o collapse.vtu --json
run collapse_d1 collapse-chord box.vtu --chord 7 --diagonal 1 -o collapse1.vtu
run smooth_dem smooth dem_small.vtu -o dem_smooth.vtu --iterations 3 --json
run smooth_dem_text smooth dem_small.vtu -o dem_smooth_t.vtu --iterations 2 --threads 1
run smooth_fixed smooth pillow.vtu -o pillow_fixed.vtu --fixed-boundary --iterations 2 --json
run smooth_bone smooth "$bone" -o bone_smooth.vtu --iterations 1 --json

# Templates.
run templates_list templates list --json
run templates_list_text templates list
run templates_enumerate templates enumerate --json
run templates_enumerate_text templates enumerate
for t in face-pillow edge-pillow vertex-pillow two-slabs one-to-six one-to-eight three-concave two-concave; do
  run "templates_export_$t" templates export "$t" -o "tmpl_$t.vtu" --json
  run "templates_export_tmpl_$t" templates export "$t" -o "tmpl_$t.tmpl"
done
run templates_export_vtk_bin templates export one-to-eight -o o8.vtk --binary
run templates_complete_two templates complete "$two" --name two-c --cell 2 -o two_c.tmpl --json
run templates_complete_two_text templates complete "$two" --name two-c --cell 2 --smooth-all -o two_ca.tmpl
run templates_complete_three templates complete "$three" --name three-c --cell 1.25 -o three_c.tmpl --json
run check_template_block check-template tmpl_two-concave.vtu --block 2,1,2 --json
run check_template_three check-template "$three" --json
run check_template_two check-template "$two"
run check_template_export check-template tmpl_one-to-eight.vtu --json
run check_template_face check-template tmpl_face-pillow.vtu --pattern 100000000000

# Refinement (the docs' and the thesis's cases; "seconds" stripped below).
run refine_table41 refine --grid 20x12x4 --region top:1 --levels 3 -o r41.vtu --json
run refine_table41_text refine --grid 20x12x4 --region top:1 --levels 2 -o r41t.vtu
run refine_box refine --grid 4x4x4 --region box:0-1,0-1,0-1 --order xyz -o rbox.vtu --json
run refine_plan refine --grid 9x9x6 --region box:3-4,3-4,0-5 --plan --json
run refine_plan_text refine --grid 20x12x4 --region top:1 --levels 3 --plan
run refine_dem_peak refine --dem "$dem" --columns 40x34 --layers 10 --depth 7000 --region box:19-22,4-7,6-9 --levels 2 -o rdem.vtu --binary --json
run refine_concave refine --grid 12x12x12 --region box:0-5,0-11,0-5 --region box:0-11,0-5,0-5 -o rconc.vtu --json
run refine_three_concave refine --dem "$dem" --columns 16x16 --layers 12 --depth 22000 --region box:2-7,2-7,2-3 \
  --region box:2-3,2-7,4-7 --region box:4-7,2-3,4-7 --smooth -o r3c.vtu --json
run refine_method3 refine --grid 12x12x12 --region box:4-7,4-7,4-7 --method 3-refinement -o r3.vtu --json
run refine_pillow1 refine --grid 12x12x12 --region box:4-7,4-7,4-7 --method pillow1 --smooth -o rp1.vtu --json
run refine_pillow2 refine --grid 8x8x8 --region box:2-5,2-5,2-5 --method pillow2 -o rp2.vtu
run refine_mesh refine box.vtu --region top:2 --smooth --freeze-unrefined -o rmesh.vtu --json
run refine_format refine --grid 4x4x4 --region box:1-2,1-2,1-2 -o rfmt.vtk --format vtu

# Refusals and usage errors (messages and exit codes).
run err_missing info missing.vtu
run err_usage info
run err_ext convert box.vtu box.xyz
run err_pillow_set pillow box.vtu --cells 0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22,23,24,25,26,27,28,29,30,31,32,33,34,35,36,37,38,39,40,41,42,43,44,45,46,47,48,49,50,51,52,53,54,55,56,57,58,59,60,61,62,63 -o x.vtu
run err_sheet dice box.vtu --sheet 99 -o x.vtu
run err_refine_closure refine --grid 6x6x6 --region box:1-1,1-1,1-1 --no-closure -o x.vtu
run err_template templates export nothing -o x.vtu
run err_dem grid --dem "$data/dem/short_row.asc" --columns 4x4 --layers 2 -o x.vtu

# Timing fields out; then the manifest.
for j in "$out"/refine_*.out; do
  sed -E -i 's/"seconds":\{[^}]*\}/"seconds":{}/g' "$j"
done
(cd "$out" && find . -type f ! -name MANIFEST -print0 | sort -z | xargs -0 sha256sum >MANIFEST)
echo "$(wc -l <"$out/MANIFEST") files in $out/MANIFEST"
