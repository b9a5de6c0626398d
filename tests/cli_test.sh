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
if run info_si 0 info "$data/elephant.off" --self-intersections; then has info_si out "self_intersections: "; fi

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
    gap=$(max_vertex_gap "$tmp/camel_ref.off" "$tmp/camel_back.off")
    if awk -v g="$gap" 'BEGIN { exit !(g < 0.002) }'; then ok; else ko "align: aligned copy is $gap away from the original"; fi
    if grep -q '"matrix"' "$tmp/align.json" && grep -q '"converged": true' "$tmp/align.json"; then ok; else ko "align json lacks matrix/converged"; fi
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
  if [ -s "$tmp/leg_1.ply" ] && [ -s "$tmp/leg_2.ply" ]; then ok; else ko "cut: the parts were not written"; fi
  if grep -q '"ms_cut"' "$tmp/cut.json" && grep -q '"faces_1"' "$tmp/cut.json"; then ok; else ko "cut: JSON fields missing"; fi
fi
if run cut_off 3 cut "$data/cow.off" --stroke "5,5,5 6,6,6" -o "$tmp/off"; then
  has cut_off out "status: stroke_off_surface"
  if [ ! -e "$tmp/off_1.off" ]; then ok; else ko "cut: wrote parts for a stroke off the surface"; fi
fi
fails_cleanly cut_bad_point "is not a point" cut "$data/cow.off" --stroke "1,2 3,4,5" -o "$tmp/bad"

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
fails_cleanly snap_bad_weights "three numbers" snap "$tmp/leg_1.ply" "$tmp/leg_2.ply" --weights 1,2 -o "$tmp/x.off"
fails_cleanly snap_bad_k "elasticity" snap "$tmp/leg_1.ply" "$tmp/leg_2.ply" --elasticity 20 -o "$tmp/x.off"

# --- deform, fill-hole, restore, run ---
cat >"$tmp/capsule.py" <<'PY'
import math, sys
R, L, rings, cyl, seg = float(sys.argv[1]), float(sys.argv[2]), 8, 24, 32
prof = [(-L - R * math.cos(0.5 * math.pi * i / rings), R * math.sin(0.5 * math.pi * i / rings)) for i in range(1, rings + 1)]
prof += [(-L + 2 * L * i / cyl, R) for i in range(1, cyl)]
prof += [(L + R * math.sin(0.5 * math.pi * i / rings), R * math.cos(0.5 * math.pi * i / rings)) for i in range(rings)]
V = [(-L - R, 0, 0)] + [(x, r * math.cos(2 * math.pi * s / seg), r * math.sin(2 * math.pi * s / seg)) for x, r in prof for s in range(seg)] + [(L + R, 0, 0)]
idx = lambda i, s: 1 + i * seg + s
F = []
for s in range(seg):
    n = (s + 1) % seg
    F.append((0, idx(0, n), idx(0, s)))
    for i in range(len(prof) - 1):
        F += [(idx(i, s), idx(i, n), idx(i + 1, n)), (idx(i, s), idx(i + 1, n), idx(i + 1, s))]
    F.append((idx(len(prof) - 1, s), idx(len(prof) - 1, n), len(V) - 1))
print("OFF\n%d %d 0" % (len(V), len(F)))
for v in V: print("%.17g %.17g %.17g" % v)
for t in F: print("3 %d %d %d" % t)
PY
if command -v python3 >/dev/null 2>&1; then
  python3 "$tmp/capsule.py" 1 3 >"$tmp/body.off"
  if run deform_capsule 0 deform "$tmp/body.off" --keep-fixed box:-5,-2,-2,-1.5,2,2 --keep-moved box:1.5,-2,-2,5,2,2 \
       --move rotate:0,0,1,60 -o "$tmp/bent.off" --json "$tmp/bent.json"; then
    has deform_capsule out "status: composed"
    has deform_capsule out "closed: true"
    if grep -q '"status": "composed"' "$tmp/bent.json"; then ok; else ko "deform: JSON status missing"; fi
  fi
  fails_cleanly deform_mirror "mirrors" deform "$tmp/body.off" --keep-fixed box:-5,-2,-2,-1.5,2,2 \
    --keep-moved box:1.5,-2,-2,5,2,2 --move mirror:1,0,0 -o "$tmp/x.off"
  cat >"$tmp/scene.json" <<'JSON'
{"steps": [
  {"op": "load", "file": "body.off", "as": "body"},
  {"op": "deform", "mesh": "body", "keep_fixed": "box:-5,-2,-2,-1.5,2,2", "keep_moved": "box:1.5,-2,-2,5,2,2",
   "move": "rotate:0,0,1,45", "as": "bent"},
  {"op": "save", "mesh": "bent", "file": "scene_bent.off"},
  {"op": "save", "mesh": "nothing", "file": "never.off"}
]}
JSON
  if run scene_fails 3 run "$tmp/scene.json" --json "$tmp/scene_report.json"; then
    has scene_fails out "step 3 save bent: ok"
    has scene_fails err "step 4 (save): no mesh named 'nothing'"
    if [ -s "$tmp/scene_bent.off" ] && [ ! -e "$tmp/never.off" ]; then ok; else ko "run: earlier output lost or later written"; fi
    if grep -q '"ok": false' "$tmp/scene_report.json"; then ok; else ko "run: JSON ok missing"; fi
  fi
fi
mkdir -p "$tmp/db" && cp "$data/bull.off" "$data/hand.off" "$tmp/db/"
if run restore_cow 0 restore "$data/cow.off" --box=-0.19,0.11,-0.1,0.0,0.31,0.1 --database "$tmp/db" -o "$tmp/restored.off" \
     --json "$tmp/restore.json"; then
  has restore_cow out "status:"
  if [ -s "$tmp/db/.graft-database.cache" ]; then ok; else ko "restore: no database cache written"; fi
  if grep -q '"levels"' "$tmp/restore.json" && grep -q '"model"' "$tmp/restore.json"; then ok; else ko "restore: JSON fields missing"; fi
fi
fails_cleanly fill_bad_box "x0,y0,z0,x1,y1,z1" fill-hole "$data/cow.off" --box 1,2,3 --database "$tmp/db" -o "$tmp/x.off"
fails_cleanly fill_no_db "not a folder" fill-hole "$data/cow.off" --box=-1,-1,-1,1,1,1 --database "$tmp/none" -o "$tmp/x.off"
if run help 0 --help; then has help out "info"; fi

echo "cli: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
