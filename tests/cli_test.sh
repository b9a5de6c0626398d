#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# End-to-end tests of the `graft` command: sample meshes, and broken files made here.
# usage: cli_test.sh GRAFT_BINARY SAMPLE_DIR SCRATCH_DIR
set -u
graft=$1 data=$2 tmp=$3
rm -rf "$tmp" && mkdir -p "$tmp"
passed=0 failed=0

ok() { passed=$((passed + 1)); }
ko() { failed=$((failed + 1)); echo "FAIL: $*"; }

# run NAME EXPECTED_STATUS ARGS... : runs graft, keeps stdout/stderr in $tmp/NAME.{out,err}
run() {
  local name=$1 want=$2; shift 2
  "$graft" "$@" >"$tmp/$name.out" 2>"$tmp/$name.err"
  local got=$?
  if [ "$got" -ne "$want" ]; then
    ko "$name: exit status $got, expected $want ($*)"; sed 's/^/  /' "$tmp/$name.err" | head -5; return 1
  fi
  return 0
}
has() {  # has NAME STREAM TEXT
  if grep -qF -- "$3" "$tmp/$1.$2"; then ok; else ko "$1: '$3' not in its std$2:"; sed 's/^/  /' "$tmp/$1.$2" | head -20; fi
}
# field NAME KEY [N]: the Nth value (default 1) of the line "KEY: v1 v2 ..." of $tmp/NAME.out
field() { awk -v k="$2:" -v n="${3:-1}" '$1 == k { print $(n + 1); exit }' "$tmp/$1.out"; }
# check CONDITION MESSAGE: an awk condition on nothing but numbers, e.g. check "1 < 2" "..."
check() { if awk "BEGIN { exit !($1) }"; then ok; else ko "$2 ($1)"; fi; }
# A failure must be one line on stderr, naming what was wrong, and no crash.
fails_cleanly() {  # fails_cleanly NAME TEXT ARGS...
  local name=$1 text=$2; shift 2
  if run "$name" 1 "$@"; then
    if [ "$(wc -l <"$tmp/$name.err")" -eq 1 ] && grep -q '^graft: error: ' "$tmp/$name.err"; then ok
    else ko "$name: expected one 'graft: error:' line on stderr, got:"; sed 's/^/  /' "$tmp/$name.err" | head -5; fi
    has "$name" err "$text"
  fi
}

# --- info on the sample meshes ---
if run info_camel 0 info "$data/camel.off" --json "$tmp/camel.json"; then
  has info_camel out "closed: true"
  has info_camel out "components: 1"
  has info_camel out "border_loops: 0"
  has info_camel out "faces: 19536"
  has info_camel out "genus: 0"
  if grep -q '"closed": true' "$tmp/camel.json" && grep -q '"components": 1' "$tmp/camel.json"; then ok; else ko "camel.json lacks the figures"; fi
fi
if run info_head 0 info "$data/head.off"; then
  has info_head out "border_loops: 3"
  has info_head out "closed: false"
fi
# Self-intersections of a known count: three pairs of triangles, each pair crossing once (a
# triangle in z = 0 pierced by a thin upright one), the pairs 10 apart (the capsule below has none).
awk 'BEGIN { printf "OFF\n18 6 0\n"
  for (k = 0; k < 3; k++) { x = 10 * k
    printf "%g 0 0\n%g 0 0\n%g 2 0\n", x, x + 2, x
    printf "%g 0.5 -1\n%g 0.5 1\n%g 0.6 1\n", x + 0.5, x + 0.6, x + 0.5 }
  for (k = 0; k < 6; k++) printf "3 %d %d %d\n", 3 * k, 3 * k + 1, 3 * k + 2 }' >"$tmp/crossing.off"
if run info_si 0 info "$tmp/crossing.off" --self-intersections --json "$tmp/si.json"; then
  has info_si out "self_intersections: 3"
  has info_si out "components: 6"
  if grep -q '"self_intersections": 3' "$tmp/si.json"; then ok; else ko "info: JSON self_intersections is not 3"; fi
fi
if run info_no_si 0 info "$tmp/crossing.off"; then
  if grep -q "self_intersections" "$tmp/info_no_si.out"; then ko "info: self_intersections counted unasked"; else ok; fi
fi

# --- bad files: exit 1 and one clear line naming the file ---
printf '' >"$tmp/empty.off"
head -c 4096 /dev/urandom >"$tmp/garbage.ply"
cp "$tmp/garbage.ply" "$tmp/garbage.stl"
cp "$tmp/garbage.ply" "$tmp/garbage.off"
head -c 300000 "$data/camel.off" >"$tmp/truncated.off"
printf 'OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n' >"$tmp/points.off"
printf 'OFF\n2000000000 2000000000 0\n0 0 0\n1 0 0\n' >"$tmp/huge.off"
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n' >"$tmp/index.off"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n' >"$tmp/nan.ply"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n' >"$tmp/inf.ply"
fails_cleanly missing "missing.off" info "$tmp/missing.off"
fails_cleanly empty "empty.off" info "$tmp/empty.off"
for f in garbage.ply garbage.stl garbage.off truncated.off points.off huge.off index.off nan.ply inf.ply; do
  fails_cleanly "bad_$f" "$f" info "$tmp/$f"
done
fails_cleanly huge_counts "more than a file of" info "$tmp/huge.off"
# NaN in a text format: named as such (it was "cannot parse it as OFF").
printf 'OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n' >"$tmp/nan_text.off"
fails_cleanly nan_text "line 4 has a coordinate 'nan'" info "$tmp/nan_text.off"
printf 'v 0 0 0\nv 1 -inf 0\nv 0 1 0\nf 1 2 3\n' >"$tmp/inf_text.obj"
fails_cleanly inf_text "coordinate 'inf'" info "$tmp/inf_text.obj"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n' >"$tmp/zero_index.obj"
fails_cleanly obj_zero_index "numbered from 1; 0 is not a point in OBJ" info "$tmp/zero_index.obj"
# A face line whose corner count the file cannot hold: refused before anything is allocated
# (until 2026-12-25 the 45-byte file below took 19 s and 15.6 GB before "cannot parse").
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2000000000 0 1 2\n' >"$tmp/corner_bomb.off"
fails_cleanly corner_bomb "a face announces 2000000000 corners" info "$tmp/corner_bomb.off"
# The same in PLY, whose lists CGAL sizes by their counts: a list of 2^31 - 1 ints in a binary
# file of 219 bytes took 30 s and 8.4 GB (2026-12-25); an element count beyond the file, too.
# A PLY header: FORMAT, vertex count, and (if given) one face whose list has that count type.
ply_header() {
  printf 'ply\nformat %s 1.0\nelement vertex %s\nproperty float x\nproperty float y\nproperty float z\n' "$1" "$2"
  if [ -n "${3:-}" ]; then printf 'element face 1\nproperty list %s int vertex_indices\n' "$3"; fi
  printf 'end_header\n'
}
{ ply_header binary_little_endian 3 int; head -c 36 /dev/zero; printf '\xff\xff\xff\x7f'; head -c 12 /dev/zero; } >"$tmp/list_bomb.ply"
fails_cleanly ply_list_bomb "a face element's list of 2147483647 values runs past the end of the file" info "$tmp/list_bomb.ply"
{ ply_header ascii 3 uchar; printf '0 0 0\n1 0 0\n0 1 0\n2000000000 0 1 2\n'; } >"$tmp/list_bomb_ascii.ply"
fails_cleanly ply_list_bomb_ascii "list of 2000000000 values runs past the end" info "$tmp/list_bomb_ascii.ply"
{ ply_header ascii 2000000000; printf '0 0 0\n'; } >"$tmp/huge.ply"
fails_cleanly ply_huge_count "announces 2000000000 vertex elements" info "$tmp/huge.ply"
# An element without properties (CGAL loops over every record) and a negative list count.
printf 'ply\nformat ascii 1.0\nelement vertex 4000000000\nend_header\n' >"$tmp/empty_element.ply"
fails_cleanly ply_empty_element "announces 4000000000 vertex elements" info "$tmp/empty_element.ply"
{ ply_header binary_little_endian 3 char; head -c 36 /dev/zero; printf '\xff'; head -c 12 /dev/zero; } >"$tmp/negative_list.ply"
fails_cleanly ply_negative_list "negative count" info "$tmp/negative_list.ply"
# A face's corner written 2.5 (CGAL read it as 2 and went on: a wrong mesh, exit 0).
printf 'OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1.5 2\n3 0 2 3\n' >"$tmp/fraction.off"
fails_cleanly off_fraction "line 7: a face's corner '1.5' is not a point's number" info "$tmp/fraction.off"
# ... while colours written as reals after the corners are read.
printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 0.5 0.25 1.0\n' >"$tmp/real_colour.off"
if run off_real_colour 0 info "$tmp/real_colour.off"; then has off_real_colour out "faces: 1"; fi
printf '1 2 3\n' >"$tmp/cloud.xyz"
fails_cleanly unknown_format "unknown mesh format" info "$tmp/cloud.xyz"
fails_cleanly no_args "graft --help" info
fails_cleanly bad_subcommand "graft --help" frobnicate
fails_cleanly bad_selection "unknown kind 'cube'" select "$data/camel.off" --select cube:1,2,3
fails_cleanly empty_selection "selects no face" select "$data/camel.off" --select sphere:100,100,100,0.1
fails_cleanly bad_transform "translate:x,y,z" transform "$data/camel.off" -t translate:1,2 -o "$tmp/t.off"
fails_cleanly bad_view "front" render "$data/camel.off" -o "$tmp/x.png" --view diagonal

# --- outputs never go over inputs, and are complete files ---
cp "$data/head.off" "$tmp/head_copy.off"
before=$(cksum <"$tmp/head_copy.off")
fails_cleanly overwrite_input "refusing to write over the input" transform "$tmp/head_copy.off" -t scale:2 -o "$tmp/head_copy.off"
fails_cleanly overwrite_input_json "refusing to write over the input" info "$tmp/head_copy.off" --json "$tmp/head_copy.off"
# Two outputs on one path, or an output into a missing folder: refused before any work, nothing
# written (until 2026-12-25 the JSON replaced the mesh, exit 0; the mesh was written before a
# --json into a missing folder failed).
rm -f "$tmp/twice.off"
fails_cleanly outputs_twice "named as two outputs" transform "$data/camel.off" -t scale:2 -o "$tmp/twice.off" --json "$tmp/twice.off"
if [ -e "$tmp/twice.off" ]; then ko "outputs_twice: $tmp/twice.off was written"; else ok; fi
rm -f "$tmp/lonely.off"
fails_cleanly json_missing_folder "does not exist" transform "$data/camel.off" -t scale:2 -o "$tmp/lonely.off" --json "$tmp/no_such_folder/x.json"
if [ -e "$tmp/lonely.off" ]; then ko "json_missing_folder: the mesh was written"; else ok; fi
fails_cleanly compose_outputs_twice "named as two outputs" compose "$data/camel.off" "$data/camel.off" --keep-a box:0,-1,-1,1,1,1 --keep-b box:-1,-1,-1,0,1,1 -o "$tmp/c2.off" --surface-out "$tmp/./c2.off"
# Options and inputs that used to be quietly replaced or misread (2026-12-25): a zero or
# negative grid, negative smoothing, an inverted box, a picture that is not a PNG, a negative
# OFF count, coordinates where lengths overflow, a move that rounding turns into another shape.
fails_cleanly compose_resolution_0 "not a number greater than 0" compose "$data/camel.off" "$data/camel.off" --keep-a box:0,-1,-1,1,1,1 --keep-b box:-1,-1,-1,0,1,1 --resolution 0 -o "$tmp/r0.off"
fails_cleanly compose_voxel_nan "not a number greater than 0" compose "$data/camel.off" "$data/camel.off" --keep-a box:0,-1,-1,1,1,1 --keep-b box:-1,-1,-1,0,1,1 --voxel-size nan -o "$tmp/r1.off"
fails_cleanly compose_smooth_negative "not a number of at least 0" compose "$data/camel.off" "$data/camel.off" --keep-a box:0,-1,-1,1,1,1 --keep-b box:-1,-1,-1,0,1,1 --smooth -1 -o "$tmp/r2.off"
fails_cleanly inverted_box "the box is inverted" select "$data/camel.off" --select box:1,1,1,0,0,0
fails_cleanly render_not_png "graft renders PNG pictures only" render "$data/camel.off" -o "$tmp/x.jpg"
if [ -e "$tmp/x.jpg" ]; then ko "render_not_png: $tmp/x.jpg was written"; else ok; fi
printf 'OFF\n-3 1 0\n' >"$tmp/negative.off"
fails_cleanly negative_count "cannot be negative" info "$tmp/negative.off"
printf 'OFF\n3 1 0\n0 0 0\n1e308 0 0\n0 1 0\n3 0 1 2\n' >"$tmp/far.off"
fails_cleanly far_coordinates "beyond 1e18" info "$tmp/far.off"
fails_cleanly move_beyond "beyond 1e18" transform "$data/camel.off" -t translate:1e308,0,0 -o "$tmp/m1.off"
fails_cleanly move_rounded_away "loses the model's shape in rounding" transform "$data/camel.off" -t translate:1e17,0,0 -o "$tmp/m2.off"
if [ -e "$tmp/m1.off" ] || [ -e "$tmp/m2.off" ]; then ko "a refused move wrote its output"; else ok; fi
if [ "$(cksum <"$tmp/head_copy.off")" = "$before" ]; then ok; else ko "the input file was changed"; fi
if ls -a "$tmp" | grep -q graft-tmp; then ko "a temporary file was left behind"; else ok; fi

# --- render, select, transform ---
if run render 0 render "$data/camel.off" "$data/head.off" -o "$tmp/two.png" --view front --size 200; then
  if [ "$(head -c 8 "$tmp/two.png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; then ok; else ko "render did not write a PNG"; fi
fi
if run select 0 select "$data/camel.off" --select "box:-1,-1,-1,1,0,1" -o "$tmp/sel.ply" --faces-out "$tmp/sel.txt" --json "$tmp/sel.json"; then
  has select out "of 19536 faces"
  n=$(wc -l <"$tmp/sel.txt")
  if [ "$n" -gt 0 ] && grep -q "\"selected_faces\": $n" "$tmp/sel.json"; then ok; else ko "select: $n lines in the face list, json disagrees"; fi
  # the face list feeds back as a selection
  if run select_again 0 select "$data/camel.off" --select "faces:$tmp/sel.txt"; then has select_again out "selected $n of"; fi
  # the coloured PLY renders with its colours
  if run render_sel 0 render "$tmp/sel.ply" -o "$tmp/sel.png" --size 128; then ok; fi
fi
if run transform 0 transform "$data/head.off" -t "rotate:0,1,0,90;translate:1,0,0" -o "$tmp/moved.ply" --json "$tmp/moved.json"; then
  has transform out "wrote"
  if grep -q '"matrix"' "$tmp/moved.json"; then ok; else ko "transform json has no matrix"; fi
  if run info_moved 0 info "$tmp/moved.ply"; then has info_moved out "border_loops: 3"; fi
fi
# --- align: a moved copy goes back where it came from ---
max_vertex_gap() {  # max_vertex_gap A.off B.off : largest coordinate difference of same-index vertices
  awk 'FNR == 1 { file++; next }
       FNR == 2 { if (file == 1) n = $1; next }
       FNR <= n + 2 { for (i = 1; i <= 3; i++) if (file == 1) v[FNR, i] = $i; else { d = $i - v[FNR, i]; if (d < 0) d = -d; if (d > m) m = d } }
       END { printf "%.9f\n", m + 0 }' "$1" "$2"
}
if run align_prep 0 transform "$data/camel.off" -t "rotate:1,2,3,140;translate:0.3,-0.2,0.5" -o "$tmp/camel_moved.off" &&
   run align_ref 0 transform "$data/camel.off" -t "scale:1" -o "$tmp/camel_ref.off" &&
   run align_head 0 select "$data/camel.off" --select "sphere:0,0.39,0.5,0.2" --faces-out "$tmp/head_faces.txt"; then
  if run align 0 align "$tmp/camel_ref.off" "$tmp/camel_moved.off" --part-a "faces:$tmp/head_faces.txt" \
       --part-b "faces:$tmp/head_faces.txt" -o "$tmp/camel_back.off" --json "$tmp/align.json"; then
    has align out "converged: true"
    has align out "status: aligned"
    # The transform did move the copy far away, and the alignment brought it back, vertex for vertex.
    gap=$(max_vertex_gap "$tmp/camel_ref.off" "$tmp/camel_moved.off")
    check "$gap > 0.3" "align: the moved copy is only $gap from the original"
    gap=$(max_vertex_gap "$tmp/camel_ref.off" "$tmp/camel_back.off")
    if awk -v g="$gap" 'BEGIN { exit !(g < 0.002) }'; then ok; else ko "align: aligned copy is $gap away from the original"; fi
    if grep -q '"matrix"' "$tmp/align.json" && grep -q '"converged": true' "$tmp/align.json"; then ok; else ko "align json lacks matrix/converged"; fi
    # The printed matrix is that transform: it takes the moved copy's vertices onto the original's.
    matrix=$(tr -d ' \n' <"$tmp/align.json" | sed 's/.*"matrix":\[\([^]]*\)\].*/\1/' | tr ',' ' ')
    gap=$(awk -v m="$matrix" 'BEGIN { split(m, M, " ") }
      FNR == 1 { file++; next } FNR == 2 { n = $1; next }
      FNR <= n + 2 { if (file == 1) { for (i = 1; i <= 3; i++) v[FNR, i] = $i; next }
        for (r = 0; r < 3; r++) { y = M[4 * r + 1] * $1 + M[4 * r + 2] * $2 + M[4 * r + 3] * $3 + M[4 * r + 4]
          d = y - v[FNR, r + 1]; if (d < 0) d = -d; if (d > g) g = d } }
      END { printf "%.9f\n", g + 0 }' "$tmp/camel_ref.off" "$tmp/camel_moved.off")
    check "$gap < 0.002" "align: the JSON matrix leaves the copy $gap from the original"
  fi
  # The camel's head has no place on the cow where it lies on the cow's surface: a best
  # effort is written, and the status says it is rough (exit 4), never "aligned".
  if run align_rough 4 align "$data/cow.off" "$tmp/camel_moved.off" --part-b "faces:$tmp/head_faces.txt" --scale \
       -o "$tmp/camel_on_cow.off" --json "$tmp/align_rough.json"; then
    has align_rough out "status: rough"
    has align_rough err "graft align: rough"
    if [ -s "$tmp/camel_on_cow.off" ] && grep -q '"status": "rough"' "$tmp/align_rough.json"; then ok
    else ko "align (rough): no output or no status in the JSON"; fi
  fi
  if run align_whole 0 align "$tmp/camel_ref.off" "$tmp/camel_moved.off" -o "$tmp/camel_back2.off"; then
    gap=$(max_vertex_gap "$tmp/camel_ref.off" "$tmp/camel_back2.off")
    if awk -v g="$gap" 'BEGIN { exit !(g < 0.002) }'; then ok; else ko "align (whole): aligned copy is $gap away"; fi
  fi
fi
fails_cleanly align_empty_part "selects no face" align "$data/camel.off" "$data/head.off" --part-a sphere:100,100,100,0.1
fails_cleanly align_overwrite "refusing to write over the input" align "$tmp/camel_ref.off" "$tmp/camel_moved.off" -o "$tmp/camel_moved.off"
# --- cut: the cow's front leg, from a stroke across its front ---
if run cut_leg 0 cut "$data/cow.off" --stroke "0.128,-0.2,0.061 0.128,-0.2,0.075 0.128,-0.2,0.089" \
     -o "$tmp/leg" --format ply --json "$tmp/cut.json"; then
  has cut_leg out "status: cut"
  has cut_leg out "border_loops_1: 1"
  has cut_leg out "border_loops_2: 1"
  # The smaller part is the leg: under the stroke (y = -0.2), below the body, and small.
  f1=$(field cut_leg faces_1) f2=$(field cut_leg faces_2)
  small=1; [ "$f2" -lt "$f1" ] && small=2
  check "$f1 + $f2 == 5804" "cut: the parts have $f1 + $f2 faces, the cow 5804"
  check "($f1 < $f2 ? $f1 : $f2) < 580" "cut: the smaller part has more than a tenth of the faces"
  if run info_leg 0 info "$tmp/leg_$small.ply" && run info_body_part 0 info "$tmp/leg_$((3 - small)).ply"; then
    check "$(field info_leg bbox_max 2) < -0.1" "cut: the small part reaches above the leg (y max $(field info_leg bbox_max 2))"
    # the front leg on the +z side (at x = 0.1, z = 0.075), not another leg
    check "$(field info_leg bbox_min 1) > 0.05 && $(field info_leg bbox_max 1) < 0.2" "cut: the small part is not at the front leg's x"
    check "$(field info_leg bbox_min 3) > 0 && $(field info_leg bbox_max 3) < 0.15" "cut: the small part is not at the front leg's z"
    check "$(field info_body_part bbox_max 2) > 0.2" "cut: the large part lost the body's top"
    has info_leg out "border_loops: 1"
  fi
  if [ -s "$tmp/leg_1.ply" ] && [ -s "$tmp/leg_2.ply" ]; then ok; else ko "cut: the parts were not written"; fi
  if grep -q '"ms_cut"' "$tmp/cut.json" && grep -q '"faces_1"' "$tmp/cut.json"; then ok; else ko "cut: JSON fields missing"; fi
fi
if run cut_off 3 cut "$data/cow.off" --stroke "5,5,5 6,6,6" -o "$tmp/off"; then
  has cut_off out "status: stroke_off_surface"
  if [ ! -e "$tmp/off_1.off" ]; then ok; else ko "cut: wrote parts for a stroke off the surface"; fi
fi
fails_cleanly cut_bad_point "is not a point" cut "$data/cow.off" --stroke "1,2 3,4,5" -o "$tmp/bad"
# The same stroke drawn on the picture graft render --view side --size 400 makes (pixels across
# the front leg, on the left of the picture, drawn the same way round): the same cut.
if run cut_screen 0 cut "$data/cow.off" --screen-stroke "160,317 155,317 150,317" --view side --size 400 \
     -o "$tmp/screen"; then
  has cut_screen out "screen_points_on_surface: 3 of 3"
  has cut_screen out "status: cut"
  check "$(field cut_screen faces_1) == $(field cut_leg faces_1) && $(field cut_screen faces_2) == $(field cut_leg faces_2)" \
    "cut: the screen stroke's parts differ from the stroke's ($(field cut_screen faces_1), $(field cut_screen faces_2))"
fi
if run cut_screen_off 3 cut "$data/cow.off" --screen-stroke "2,2 3,3" --view side --size 400 -o "$tmp/screen_off"; then
  has cut_screen_off out "screen_points_on_surface: 0 of 2"
  has cut_screen_off out "status: stroke_off_surface"
fi
fails_cleanly cut_both "excludes" cut "$data/cow.off" --stroke "0,0,0" --screen-stroke "1,1" -o "$tmp/both"
fails_cleanly cut_view_alone "requires" cut "$data/cow.off" --stroke "0,0,0" --view side -o "$tmp/alone"

# --- compose: a cow's head on a bull ---
if run compose 0 compose "$data/cow.off" "$data/bull.off" --keep-a "box:0.3,-1,-1,1,1,1" --keep-b "box:0,-1,-1,1,1,1" \
     --move-b "mirror:1,0,0" --resolution 64 -o "$tmp/cowbull.ply" --surface-out "$tmp/surface.off" \
     --labels-out "$tmp/labels.txt" --json "$tmp/compose.json"; then
  has compose out "status: composed"
  has compose out "closed: true"
  if run info_composed 0 info "$tmp/cowbull.ply"; then
    has info_composed out "closed: true"
    has info_composed out "components: 1"
  fi
  if grep -q '"status": "composed"' "$tmp/compose.json" && grep -q '"ms_cut"' "$tmp/compose.json" &&
     grep -q '"voxels_intersection"' "$tmp/compose.json"; then ok; else ko "compose json lacks status/timings/counts"; fi
  dims=$(sed -n 2p "$tmp/labels.txt")
  if [ "$(head -1 "$tmp/labels.txt")" = "graft-voxel-labels 1" ] && [ -n "$dims" ]; then ok; else ko "labels file header"; fi
  if run info_surface 0 info "$tmp/surface.off"; then has info_surface out "faces: "; fi
fi
if run compose_split 0 compose "$data/cow.off" "$data/bull.off" --keep-a "box:0.3,-1,-1,1,1,1" --keep-b "box:0,-1,-1,1,1,1" \
     --move-b "mirror:1,0,0" --resolution 48 --no-stitch --format ply -o "$tmp/parts"; then
  if [ -s "$tmp/parts_a.ply" ] && [ -s "$tmp/parts_b.ply" ]; then ok; else ko "--no-stitch did not write PREFIX_a.ply and PREFIX_b.ply"; fi
fi
# constraints that meet: a status, not an error; nothing written
if run compose_conflict 3 compose "$data/cow.off" "$data/bull.off" --keep-a "box:-1,-1,-1,1,1,1" --keep-b "box:-1,-1,-1,1,1,1" \
     --resolution 32 -o "$tmp/never.ply"; then
  has compose_conflict out "status: conflict"
  if [ -e "$tmp/never.ply" ]; then ko "a failed composition wrote its output"; else ok; fi
fi
# A result that breaks the guarantee: written, exit 4, its status and counts. The cow's head on
# the bull in a transition volume of voxels of 0.01 (the voxel clip and zipper): the seam folds.
# The written file's crossings are the inputs' own that were kept plus the new ones.
if run compose_flawed 4 compose "$data/cow.off" "$data/bull.off" --keep-a box:0.3,-1,-1,1,1,1 \
     --keep-b box:0,-1,-1,1,1,1 --move-b mirror:1,0,0 --volume -0.52,-0.38,-0.46,0.52,0.38,0.46 --voxel-size 0.01 \
     -o "$tmp/flawed.off" --json "$tmp/flawed.json"; then
  has compose_flawed out "status: self_intersecting"
  if run flawed_info 0 info "$tmp/flawed.off" --self-intersections; then
    printed=$(grep -o '"new_self_intersections": [0-9]*' "$tmp/flawed.json" | grep -o '[0-9]*$')
    check "$(field flawed_info self_intersections) >= $printed && $printed > 0" \
      "compose: new_self_intersections ($printed) is more than the written file has"
  fi
fi
# eight.off (no crossings of its own) with a copy turned by 10 degrees: joined on the
# transition surface, closed and with no crossings in the written file.
if run compose_eight 0 compose "$data/eight.off" "$data/eight.off" --keep-a box:-1,-1,-1,1,1,-0.2 \
     --keep-b box:-1,-1,0.2,1,1,1 --move-b rotate:1,0,0,10,0,0,0 -o "$tmp/eight.off"; then
  if run eight_info 0 info "$tmp/eight.off" --self-intersections; then
    check "$(field eight_info self_intersections) == 0" "compose: the eight's seam crosses itself"
    has eight_info out "closed: true"
  fi
fi
# CGAL's hand with a copy turned by 20 degrees (the compose family's case): the paper's eq. 2
# (--cap-cost 0) cuts between the two surfaces where they are a few voxels apart; the seam's
# strips span from one cut curve to the other with no point of their own (exit 0; the
# transition surface's own triangles there were a cap over 1% of the vertices). Charging for
# the cap, the default cuts where they meet (exit 0).
hand_args=(compose "$data/hand.off" "$data/hand.off" --keep-a box:-0.4542,-0.4147,-0.5156,0.4542,0.4147,-0.2
  --keep-b box:-0.4542,-0.4147,0.2,0.4542,0.4147,0.5156 --move-b rotate:0.42184870438598021,-0.9066662399184553,0,20)
if run compose_hand_eq2 0 "${hand_args[@]}" --cap-cost 0 -o "$tmp/hand_eq2.off"; then
  has compose_hand_eq2 out "status: composed"
fi
# The knot with a copy turned by 40 degrees (the family's knot/turn40): the cut goes through a
# part of the tube that only one copy has, and closes it with a cap (exit 4, capped).
if run compose_knot_capped 4 compose "$data/knot.off" "$data/knot.off" --keep-a box:-0.515,-0.515,-0.257,-0.2,0.515,0.257 \
  --keep-b box:0.2,-0.515,-0.257,0.515,0.515,0.257 --move-b rotate:0,-0.33935122548371288,0.94065973963102212,40 \
  -o "$tmp/knot_capped.off"; then
  has compose_knot_capped out "status: capped"
fi
if run compose_hand 0 "${hand_args[@]}" -o "$tmp/hand.off" --json "$tmp/hand.json"; then
  has compose_hand out "status: composed"
  if run hand_info 0 info "$tmp/hand.off"; then has hand_info out "closed: true"; fi
fi
fails_cleanly compose_bad_cap_cost "at least 0" "${hand_args[@]}" --cap-cost -1 -o "$tmp/x.ply"
fails_cleanly compose_bad_volume "x0,y0,z0,x1,y1,z1" compose "$data/cow.off" "$data/bull.off" --keep-a "box:0.3,-1,-1,1,1,1" \
  --keep-b "box:0,-1,-1,1,1,1" --volume 1,2,3 -o "$tmp/x.ply"
fails_cleanly compose_too_fine "MiB" compose "$data/cow.off" "$data/bull.off" --keep-a "box:0.3,-1,-1,1,1,1" \
  --keep-b "box:0,-1,-1,1,1,1" --resolution 20000 -o "$tmp/x.ply"
# --- snap: the two parts of the cut leg meet edge to edge, without overlap: a status ---
if [ -s "$tmp/leg_1.ply" ] && run snap_touching 3 snap "$tmp/leg_1.ply" "$tmp/leg_2.ply" -o "$tmp/snapped.off" \
     --json "$tmp/snap.json"; then
  has snap_touching out "status: not_enough_overlap"
  if [ ! -e "$tmp/snapped.off" ]; then ok; else ko "snap: wrote a mesh without snapping"; fi
  if grep -q '"status": "not_enough_overlap"' "$tmp/snap.json" && grep -q '"ms_total"' "$tmp/snap.json"; then ok; else
    ko "snap: JSON fields missing"; fi
fi
if run snap_closed 3 snap "$tmp/leg_1.ply" "$data/cow.off" -o "$tmp/snapped.off"; then
  has snap_closed out "part B has no boundary loop"
fi
# The cow in two halves that share a band across its middle: they snap and merge into one closed mesh.
# split_cow lower|upper AXIS HALF: the cow's faces whose centroid's coordinate AXIS (1 x, 2 y,
# 3 z) is below HALF / above -HALF
split_cow() {
  awk -v side="$1" -v axis="$2" -v half="$3" 'NR == 1 { next } NR == 2 { nv = $1; next } NF == 0 { next }
    seen < nv { X[seen] = $axis; L[seen++] = $0; next }
    { c = (X[$2] + X[$3] + X[$4]) / 3; if ((side == "lower" && c < half) || (side == "upper" && c > -half)) F[k++] = $0 }
    END { printf "OFF\n%d %d 0\n", nv, k; for (i = 0; i < nv; i++) print L[i]; for (i = 0; i < k; i++) print F[i] }' "$data/cow.off"
}
split_cow lower 1 0.06 >"$tmp/cow_lower.off"
split_cow upper 1 0.06 >"$tmp/cow_upper.off"
if run snap_cow 0 snap "$tmp/cow_lower.off" "$tmp/cow_upper.off" -o "$tmp/cow_snapped.off" --json "$tmp/snap_cow.json"; then
  has snap_cow out "status: snapped"
  if run info_snapped 0 info "$tmp/cow_snapped.off"; then
    has info_snapped out "closed: true"
    has info_snapped out "components: 1"
  fi
  if grep -q '"status": "snapped"' "$tmp/snap_cow.json"; then ok; else ko "snap: JSON status missing"; fi
fi
fails_cleanly snap_bad_weights "three numbers" snap "$tmp/leg_1.ply" "$tmp/leg_2.ply" --weights 1,2 -o "$tmp/x.off"
fails_cleanly snap_bad_k "elasticity" snap "$tmp/leg_1.ply" "$tmp/leg_2.ply" --elasticity 20 -o "$tmp/x.off"
# The cow cut across y = 0 with a thin shared band (0.012 wide), the upper half shrunk by 10%
# about the origin, so that the two halves no longer share their surface: the merge is flawed
# (its seam crosses faces). Written, exit 4, status merge_flawed with its reason, and the file
# is as flawed as the report says. (Until 2026-12-25 this case turned the upper half by 4
# degrees and pushed it by 1% of the diagonal; since the region fit samples the faces that
# snaps cleanly.)
split_cow lower 2 0.006 >"$tmp/cow_below.off"
split_cow upper 2 0.006 >"$tmp/cow_above.off"
run cow_above_moved 0 transform "$tmp/cow_above.off" -o "$tmp/cow_above_moved.off" \
  -t "scale:0.9"
if run snap_flawed 4 snap "$tmp/cow_below.off" "$tmp/cow_above_moved.off" --anchor-a -o "$tmp/cow_flawed.off" \
     --json "$tmp/snap_flawed.json"; then
  has snap_flawed out "status: merge_flawed"
  if grep -q '"status": "merge_flawed"' "$tmp/snap_flawed.json"; then ok; else ko "snap: JSON status is not merge_flawed"; fi
  has snap_flawed out "reason: "
  if run info_snap_flawed 0 info "$tmp/cow_flawed.off"; then
    check "$(field info_snap_flawed border_loops) == $(field snap_flawed open_loops)" "snap: the written mesh's border loops are not the reported ones"
    check "$(field info_snap_flawed components) == $(field snap_flawed pieces)" "snap: the written mesh's pieces are not the reported ones"
    check "$(field snap_flawed self_intersections) > 0" "snap: a flawed merge whose report names no flaw"
  fi
fi

# --- deform, fill-hole, restore, run ---
# A capsule (radius R, cylinder from -L to L along x), closed and outward, made by awk (always
# there, unlike python3: nothing below is skipped).
capsule() {  # capsule R L > FILE.off
  awk -v R="$1" -v L="$2" 'BEGIN {
    pi = atan2(0, -1); rings = 8; cyl = 24; seg = 32; n = 0
    for (i = 1; i <= rings; i++) { px[n] = -L - R * cos(0.5 * pi * i / rings); pr[n] = R * sin(0.5 * pi * i / rings); n++ }
    for (i = 1; i < cyl; i++) { px[n] = -L + 2 * L * i / cyl; pr[n] = R; n++ }
    for (i = 0; i < rings; i++) { px[n] = L + R * sin(0.5 * pi * i / rings); pr[n] = R * cos(0.5 * pi * i / rings); n++ }
    nv = n * seg + 2; last = nv - 1; nf = 0
    for (s = 0; s < seg; s++) {
      t = (s + 1) % seg
      f[nf++] = sprintf("3 0 %d %d", 1 + t, 1 + s)
      for (i = 0; i < n - 1; i++) {
        f[nf++] = sprintf("3 %d %d %d", 1 + i * seg + s, 1 + i * seg + t, 1 + (i + 1) * seg + t)
        f[nf++] = sprintf("3 %d %d %d", 1 + i * seg + s, 1 + (i + 1) * seg + t, 1 + (i + 1) * seg + s)
      }
      f[nf++] = sprintf("3 %d %d %d", 1 + (n - 1) * seg + s, 1 + (n - 1) * seg + t, last)
    }
    printf "OFF\n%d %d 0\n", nv, nf
    printf "%.17g 0 0\n", -L - R
    for (i = 0; i < n; i++) for (s = 0; s < seg; s++)
      printf "%.17g %.17g %.17g\n", px[i], pr[i] * cos(2 * pi * s / seg), pr[i] * sin(2 * pi * s / seg)
    printf "%.17g 0 0\n", L + R
    for (k = 0; k < nf; k++) print f[k]
  }'
}
capsule 1 3 >"$tmp/body.off"
if run info_body 0 info "$tmp/body.off"; then
  has info_body out "closed: true"
  has info_body out "genus: 0"
  has info_body out "faces: 2496"
fi
if run info_body_si 0 info "$tmp/body.off" --self-intersections; then has info_body_si out "self_intersections: 0"; fi
if run deform_capsule 0 deform "$tmp/body.off" --keep-fixed box:-5,-2,-2,-1.5,2,2 --keep-moved box:1.5,-2,-2,5,2,2 \
     --move rotate:0,0,1,60 -o "$tmp/bent.off" --json "$tmp/bent.json"; then
  has deform_capsule out "status: composed"
  has deform_capsule out "closed: true"
  if grep -q '"status": "composed"' "$tmp/bent.json"; then ok; else ko "deform: JSON status missing"; fi
  # The moved end turned by 60 degrees about z: its cap reaches y = 3 sin 60 + 1 = 3.6; the fixed end stays at x = -4.
  if run info_bent 0 info "$tmp/bent.off"; then
    check "$(field info_bent bbox_max 2) > 3.5 && $(field info_bent bbox_max 2) < 3.61" "deform: the moved end is not where 60 degrees put it"
    check "$(field info_bent bbox_min 1) == -4" "deform: the fixed end moved"
    has info_bent out "components: 1"
  fi
fi
# A move that takes the clone away from the original: nothing to join, status 3, nothing written.
if run deform_apart 3 deform "$tmp/body.off" --keep-fixed box:-5,-2,-2,-1.5,2,2 --keep-moved box:1.5,-2,-2,5,2,2 \
     --move translate:0,100,0 -o "$tmp/apart.off"; then
  has deform_apart out "status: no_overlap"
  if [ ! -e "$tmp/apart.off" ]; then ok; else ko "deform: wrote a mesh for a failed composition"; fi
fi
# The knot with one end turned by 40 degrees (as compose_knot_capped): the cut goes through a part
# of the tube only one copy has and closes it with a cap; written, exit 4, status capped. (knot1
# turned by 30 degrees was capped too until the seam's strips joined its strands.)
if run deform_flawed 4 deform "$data/knot.off" --keep-fixed box:-9,-9,-9,-0.2,9,9 --keep-moved box:0.2,-9,-9,9,9,9 \
     --move rotate:0,-0.33935122548371288,0.94065973963102212,40,0,0,0 -o "$tmp/layers.off"; then
  has deform_flawed out "status: capped"
  if [ -s "$tmp/layers.off" ]; then ok; else ko "deform: a flawed result was not written"; fi
fi
# A move too small to separate the clone from the original: one model, not two layers.
if run deform_tiny 0 deform "$data/cow.off" --keep-fixed box:-1,-1,-1,-0.2,1,1 --keep-moved box:0.2,-1,-1,1,1,1 \
     --move translate:0.0001,0,0 -o "$tmp/tiny.off"; then
  has deform_tiny out "status: composed"
fi
fails_cleanly deform_mirror "mirrors" deform "$tmp/body.off" --keep-fixed box:-5,-2,-2,-1.5,2,2 \
  --keep-moved box:1.5,-2,-2,5,2,2 --move mirror:1,0,0 -o "$tmp/x.off"
cat >"$tmp/scene.json" <<'JSON'
{"steps": [
{"op": "load", "file": "body.off", "as": "body"},
{"op": "deform", "mesh": "body", "keep_fixed": "box:-5,-2,-2,-1.5,2,2", "keep_moved": "box:1.5,-2,-2,5,2,2",
 "move": "rotate:0,0,1,45", "as": "bent"},
{"op": "save", "mesh": "bent", "file": "scene_bent.off"},
{"op": "load", "file": "nowhere.off", "as": "nothing"}
]}
JSON
# A step that fails as it runs (a file that is not there) stops the scene; what earlier steps
# saved stays.
if run scene_fails 3 run "$tmp/scene.json" --json "$tmp/scene_report.json"; then
  has scene_fails out "step 3 save bent: ok"
  has scene_fails err "step 4 (load): '$tmp/nowhere.off': no such file"
  if [ -s "$tmp/scene_bent.off" ]; then ok; else ko "run: earlier output lost"; fi
  if grep -q '"ok": false' "$tmp/scene_report.json"; then ok; else ko "run: JSON ok missing"; fi
fi
# A scene that names a mesh no step makes is refused whole, before its first step runs.
rm -f "$tmp/scene_bent.off"
sed 's/{"op": "load", "file": "nowhere.off", "as": "nothing"}/{"op": "save", "mesh": "nothing", "file": "never.off"}/' \
  "$tmp/scene.json" >"$tmp/scene_unknown_mesh.json"
fails_cleanly scene_unknown_mesh "step 4 (save): no mesh named 'nothing'" run "$tmp/scene_unknown_mesh.json"
if [ -e "$tmp/scene_bent.off" ] || [ -e "$tmp/never.off" ]; then ko "run: a refused scene wrote a file"; else ok; fi
# The same scene without its failing step runs through.
grep -v '"nothing"' "$tmp/scene.json" | sed 's/"scene_bent.off"}, *$/"scene_bent.off"}/' >"$tmp/scene_ok.json"
if run scene_ok 0 run "$tmp/scene_ok.json"; then
  has scene_ok out "step 3 save bent: ok"
  if run info_scene_bent 0 info "$tmp/scene_bent.off"; then has info_scene_bent out "closed: true"; fi
fi
# A scene whose deform step is flawed (the knot turned, as deform_flawed): it goes on, saves, exits 4.
cp "$data/knot.off" "$tmp/knot.off"
cat >"$tmp/scene_flawed.json" <<'JSON'
{"steps": [
{"op": "load", "file": "knot.off", "as": "knot"},
{"op": "deform", "mesh": "knot", "keep_fixed": "box:-9,-9,-9,-0.2,9,9", "keep_moved": "box:0.2,-9,-9,9,9,9",
 "move": "rotate:0,-0.33935122548371288,0.94065973963102212,40,0,0,0", "as": "turned"},
{"op": "save", "mesh": "turned", "file": "scene_turned.off"}
]}
JSON
if run scene_flawed 4 run "$tmp/scene_flawed.json" --json "$tmp/scene_flawed_report.json"; then
  has scene_flawed out "step 2 deform turned: flawed, capped"
  has scene_flawed out "step 3 save turned: ok"
  if [ -s "$tmp/scene_turned.off" ]; then ok; else ko "run: the flawed step's result was not saved"; fi
  if grep -q '"flawed": true' "$tmp/scene_flawed_report.json"; then ok; else ko "run: JSON flawed missing"; fi
fi
# A scene that saves a file and loads it again in the same run: the outputs are committed
# together at the end, so the load reads what the save staged.
cat >"$tmp/scene_reload.json" <<'JSON'
{"steps": [
{"op": "load", "file": "body.off", "as": "body"},
{"op": "move", "mesh": "body", "transform": "translate:1,0,0", "as": "moved"},
{"op": "save", "mesh": "moved", "file": "scene_moved.off"},
{"op": "load", "file": "scene_moved.off", "as": "again"},
{"op": "save", "mesh": "again", "file": "scene_again.off"}
]}
JSON
if run scene_reload 0 run "$tmp/scene_reload.json"; then
  if cmp -s "$tmp/scene_moved.off" "$tmp/scene_again.off"; then ok; else ko "run: a file saved and loaded again differs"; fi
  if ls -a "$tmp" | grep -q 'graft-tmp'; then ko "run: a temporary file was left"; else ok; fi
fi
printf '{"steps": [' >"$tmp/bad_scene.json"
fails_cleanly run_bad_json "not valid JSON" run "$tmp/bad_scene.json"
# A misspelt field refuses the scene before any step runs (until 2026-12-25 it was ignored and
# the default used; later the steps before it ran first).
cat >"$tmp/typo_scene.json" <<JSON
{"steps": [
  {"op": "load", "file": "$data/camel.off", "as": "c"},
  {"op": "compose", "a": "c", "b": "c", "keep_a": "box:0,-1,-1,1,1,1", "keep_b": "box:-1,-1,-1,0,1,1", "resolutoin": 32, "as": "x"},
  {"op": "save", "mesh": "x", "file": "$tmp/typo_out.off"}
]}
JSON
fails_cleanly scene_typo 'step 2 (compose): unknown field "resolutoin"' run "$tmp/typo_scene.json"
if [ -e "$tmp/typo_out.off" ]; then ko "run: a scene with a misspelt field wrote its output"; else ok; fi
# fill-hole and restore: a database of the bull, the hand and a copy of the cow moved by 2 mm
# (none of its points where the input's are).
mkdir -p "$tmp/db" && cp "$data/bull.off" "$data/hand.off" "$tmp/db/"
run db_copy 0 transform "$data/cow.off" -t translate:0.002,0.001,-0.001 -o "$tmp/db/cow_copy.off"
# nearest_gap FILE.off x y z: the distance from the point to the nearest vertex of the file
nearest_gap() {
  awk -v x="$2" -v y="$3" -v z="$4" 'NR == 1 { next } NR == 2 { nv = $1; next } NF == 0 { next }
    n < nv { d = ($1 - x)^2 + ($2 - y)^2 + ($3 - z)^2; if (n == 0 || d < best) best = d; n++ }
    END { printf "%.9f\n", sqrt(best) }' "$1"
}
box=-0.19,0.11,-0.1,0.0,0.31,0.1
# holed BOX FILE.off: the mesh without the faces whose three corners are in the box (their
# points left, unused)
holed() {
  awk -v b="$1" 'BEGIN { split(b, B, ",") }
    NR == 1 { next } NR == 2 { nv = $1; nf = $2; next }
    NF == 0 { next }
    nv_seen < nv { P[nv_seen, 1] = $1; P[nv_seen, 2] = $2; P[nv_seen, 3] = $3; L[nv_seen++] = $0; next }
    { inside = 1
      for (c = 2; c <= 4; c++) for (k = 1; k <= 3; k++) if (P[$c, k] < B[k] || P[$c, k] > B[k + 3]) inside = 0
      if (!inside) F[kept++] = $0 }
    END { printf "OFF\n%d %d 0\n", nv, kept; for (i = 0; i < nv; i++) print L[i]; for (i = 0; i < kept; i++) print F[i] }' "$2"
}
# The cow with a hole in its back.
holed "$box" "$data/cow.off" >"$tmp/with_hole.off"
if run info_hole 0 info "$tmp/with_hole.off"; then
  has info_hole out "closed: false"
  has info_hole out "border_loops: 1"
fi
# The box drawn exactly on the hole and the copy 2 mm off the input's surface: the copy's
# surface over the hole is zipped to its rim (the rim join), and the result is closed.
if run fill_cow_rim 0 fill-hole "$tmp/with_hole.off" --box="$box" --database "$tmp/db" -o "$tmp/filled.off" --json "$tmp/fill.json"; then
  has fill_cow_rim out "status: repaired"
  has fill_cow_rim out "model: cow_copy"
  has fill_cow_rim out "closed: true"
  if grep -q '"status": "repaired"' "$tmp/fill.json" && grep -q '"join": "rim"' "$tmp/fill.json"; then ok; else ko "fill-hole: the JSON does not say repaired by the rim join"; fi
  if [ -s "$tmp/db/.graft-database.cache" ]; then ok; else ko "fill-hole: no database cache written"; fi
  if grep -q '"scores"' "$tmp/fill.json" && grep -q '"model": "cow_copy"' "$tmp/fill.json"; then ok; else ko "fill-hole: JSON fields missing"; fi
  if run info_filled 0 info "$tmp/filled.off"; then has info_filled out "closed: true"; fi
fi
# A box over half of the hole: that hole's rim is not in the box, so it is not the rim join's
# to close; the composition closes what is in the box and the rest stays open, so the result
# has border edges the input did not have: status flawed, exit 4, written all the same.
if run fill_cow 4 fill-hole "$tmp/with_hole.off" --box=-0.19,0.11,-0.1,-0.095,0.31,0.1 --database "$tmp/db" \
  -o "$tmp/filled_half.off" --json "$tmp/fill_half.json"; then
  has fill_cow out "status: flawed"
  has fill_cow out "border edges the input did not have"
  if grep -q '"status": "flawed"' "$tmp/fill_half.json" && grep -q '"join": "compose"' "$tmp/fill_half.json"; then ok; else ko "fill-hole: the JSON does not say flawed after the composition"; fi
  if [ -s "$tmp/filled_half.off" ]; then ok; else ko "fill-hole: the flawed result was not written"; fi
fi
# A cache never replaces a mesh: --cache naming a mesh file is bad input, and the file stays.
cp "$data/hand.off" "$tmp/hand_keep.off"
fails_cleanly fill_cache_mesh "mesh file" fill-hole "$tmp/with_hole.off" --box="$box" --database "$tmp/db" \
  --cache "$tmp/hand_keep.off" -o "$tmp/never.off"
if cmp -s "$data/hand.off" "$tmp/hand_keep.off"; then ok; else ko "fill-hole: --cache replaced a mesh file"; fi
# Restoring a dent in the cow's back: the vertex on the back at (-0.0962309, 0.208056, 0) and
# those within 0.05 of it pushed down by up to 0.03; the box around it, 0.14 each way.
dent=-0.0962309,0.208056,0
rbox=-0.2362309,0.068056,-0.14,0.0437691,0.348056,0.14
awk -v c="$dent" -v r=0.05 -v depth=0.03 'BEGIN { split(c, C, ",") }
  NR == 1 { print; next } NR == 2 { nv = $1; print; next } NF == 0 { next }
  n < nv { n++; d = sqrt(($1 - C[1])^2 + ($2 - C[2])^2 + ($3 - C[3])^2); y = $2
    if (d < r) { w = 1 - (d / r)^2; y -= depth * w * w }
    printf "%.17g %.17g %.17g\n", $1, y, $3; next }
  { print }' "$data/cow.off" >"$tmp/dented.off"
check "$(nearest_gap "$tmp/dented.off" -0.0962309 0.208056 0) > 0.02" "restore: the dent was not made"
if run restore_cow 0 restore "$tmp/dented.off" --box="$rbox" --database "$tmp/db" -o "$tmp/restored.off" \
     --json "$tmp/restore.json"; then
  has restore_cow out "status: repaired"
  has restore_cow out "model: cow_copy"
  has restore_cow out "closed: true"
  if grep -q '"scores"' "$tmp/restore.json" && grep -q '"model": "cow_copy"' "$tmp/restore.json"; then ok; else ko "restore: JSON fields missing"; fi
  # the back is where it was before the dent (within the copy's 2 mm and a little)
  check "$(nearest_gap "$tmp/restored.off" -0.0962309 0.208056 0) < 0.008" "restore: the dent is still there"
  if run info_restored 0 info "$tmp/restored.off"; then
    has info_restored out "closed: true"
    has info_restored out "components: 1"
  fi
fi
# The two gates of the match are the user's to set: a copy 2 mm off strays by more than 0.01%
# of the box's diagonal, and scores above 0; a negative gate is bad input.
if run restore_strict 3 restore "$tmp/dented.off" --box="$rbox" --database "$tmp/db" --max-deviation 0.01 \
     -o "$tmp/never_restored.off"; then
  has restore_strict out "status: no_match"
  has restore_strict out "above max_deviation 0.010000%"
  if [ ! -e "$tmp/never_restored.off" ]; then ok; else ko "restore: a no_match wrote a mesh"; fi
fi
if run restore_score 3 restore "$tmp/dented.off" --box="$rbox" --database "$tmp/db" --max-score 0 -o "$tmp/never_restored.off"; then
  has restore_score out "above max_score 0.000000"
fi
fails_cleanly restore_negative "at least 0" restore "$tmp/dented.off" --box="$rbox" --database "$tmp/db" --max-score -1 \
  -o "$tmp/never_restored.off"
# A clean fill: the capsule with a hole in its top (the faces within the inner box), filled from a
# database of the bull and a copy of the capsule moved by 2 mm, the query box around the hole.
mkdir -p "$tmp/db_capsule" && cp "$data/bull.off" "$tmp/db_capsule/"
run db_capsule_copy 0 transform "$tmp/body.off" -t translate:0.002,0.001,-0.001 -o "$tmp/db_capsule/body_copy.off"
holed -0.8,0.2,-0.7,0.8,1.3,0.7 "$tmp/body.off" >"$tmp/body_holed.off"
if run info_body_holed 0 info "$tmp/body_holed.off"; then has info_body_holed out "border_loops: 1"; fi
if run fill_capsule 0 fill-hole "$tmp/body_holed.off" --box=-1.4,-0.2,-1.3,1.4,1.3,1.3 --database "$tmp/db_capsule" \
     -o "$tmp/body_filled.off"; then
  has fill_capsule out "status: repaired"
  has fill_capsule out "model: body_copy"
  if run info_body_filled 0 info "$tmp/body_filled.off" --self-intersections; then
    has info_body_filled out "closed: true"
    has info_body_filled out "components: 1"
    has info_body_filled out "self_intersections: 0"
    # the top is back: the surface reaches y = 1 (within the copy's 2 mm) over the hole
    check "$(field info_body_filled bbox_max 2) > 0.99 && $(field info_body_filled bbox_max 2) < 1.01" "fill-hole: the capsule's top is not back"
  fi
  # (a vertex of the copy's patch near the top: the capsule's edges are about 0.1 long)
  check "$(nearest_gap "$tmp/body_filled.off" 0 1 0) < 0.05" "fill-hole: no surface where the hole was"
fi
# The man, who crosses himself, restored in a box round his middle from a copy moved by 2 mm:
# the patch is joined away from his own crossings; repaired, closed, one piece, and no
# crossing pairs but his own 848.
mkdir -p "$tmp/db_man" && cp "$data/bull.off" "$tmp/db_man/"
run db_man_copy 0 transform "$data/man.off" -t translate:0.002,0.001,-0.001 -o "$tmp/db_man/man_copy.off"
if run restore_man 0 restore "$data/man.off" --box=-0.2,-0.2,-0.1,0.2,0.2,0.1 --database "$tmp/db_man" \
     -o "$tmp/man_restored.off" --json "$tmp/restore_man.json"; then
  has restore_man out "status: repaired"
  if run info_man_restored 0 info "$tmp/man_restored.off" --self-intersections; then
    has info_man_restored out "closed: true"
    has info_man_restored out "components: 1"
    has info_man_restored out "self_intersections: 848"
  fi
fi
# Restoring the cow with the hole in its back (restore keeps the input near the box's sides,
# so the hole's rim stays where the box is drawn on it): written, exit 4, status flawed, and
# the file is open as the report says.
if run restore_flawed 4 restore "$tmp/with_hole.off" --box="$box" --database "$tmp/db" -o "$tmp/restore_flawed.off" \
     --json "$tmp/restore_flawed.json"; then
  has restore_flawed out "status: flawed"
  has restore_flawed out "closed: false"
  if run info_restore_flawed 0 info "$tmp/restore_flawed.off"; then has info_restore_flawed out "closed: false"; fi
fi
# A database with nothing like the cow's back: status no_match, exit 3, no mesh written.
mkdir -p "$tmp/db_hand" && cp "$data/hand.off" "$tmp/db_hand/"
for what in fill-hole restore; do
  if run "${what}_no_match" 3 "$what" "$tmp/with_hole.off" --box="$box" --database "$tmp/db_hand" -o "$tmp/${what}_never.off"; then
    has "${what}_no_match" out "status: no_match"
    if [ ! -e "$tmp/${what}_never.off" ]; then ok; else ko "$what: wrote a mesh without a match"; fi
  fi
done
fails_cleanly restore_bad_box "x0,y0,z0,x1,y1,z1" restore "$data/cow.off" --box 1,2,3 --database "$tmp/db" -o "$tmp/x.off"
fails_cleanly fill_bad_box "x0,y0,z0,x1,y1,z1" fill-hole "$data/cow.off" --box 1,2,3 --database "$tmp/db" -o "$tmp/x.off"
fails_cleanly fill_no_db "not a folder" fill-hole "$data/cow.off" --box=-1,-1,-1,1,1,1 --database "$tmp/none" -o "$tmp/x.off"
if run help 0 --help; then has help out "info"; fi

echo "cli: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
