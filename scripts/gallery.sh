#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The papers' figures as a gallery: one scene per figure, built from CGAL's sample meshes with
# the graft command (its sub-commands and `graft run` scenes from examples/gallery/), each
# result measured on the written file by `graft info --self-intersections --json`.
#
# usage: scripts/gallery.sh [GRAFT_BINARY [SAMPLE_DIR [OUT_DIR]]] [--no-pictures]
#   defaults: build/bin/graft, build/data/meshes, out/gallery
# writes OUT_DIR/NAME_before.png and NAME_after.png (480 px), OUT_DIR/figures.tsv (one line
# per result: name, closed, pieces, border edges, crossings, the inputs' crossings, seconds)
# and OUT_DIR/figures.md (the same as a markdown table). Exit 1 when a step fails to run.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
pictures=1
args=()
for a in "$@"; do if [ "$a" = --no-pictures ]; then pictures=0; else args+=("$a"); fi; done
g=$(realpath "${args[0]:-$here/build/bin/graft}")
data=$(realpath "${args[1]:-$here/build/data/meshes}")
out=${args[2]:-$here/out/gallery}
mkdir -p "$out"
out=$(realpath "$out")
w=$out/work
rm -rf "$w" && mkdir -p "$w"
mesh_awk=$here/scripts/gallery_mesh.awk
scenes=$here/examples/gallery
size=480
: >"$out/figures.tsv"

part() { awk -v op="$1" -v where="$2" -f "$mesh_awk" "$3" >"$4"; }   # part keep|drop SHAPES IN OUT
end_of() { awk -v op=end -v where="$1" -f "$mesh_awk" "$2"; }        # end_of SHAPES PART
paste_on() {  # paste_on HOST_END GUEST_END PUSH GUEST_IN GUEST_OUT: a loose drag of the guest
  local m
  m=$(awk -v op=paste -v host="$1" -v guest="$2" -v push="$3" -f "$mesh_awk" /dev/null)
  "$g" transform "$4" -t "$m" -o "$5" >/dev/null
}
# q: a step that must make its result; exit 4 (a result written that breaks its guarantee: an
# open seam, new crossings) counts, since the gallery measures and shows such results too.
q() {
  local rc=0
  "$g" "$@" >>"$w/log.txt" 2>&1 || rc=$?
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 4 ]; then echo "gallery: failed: graft $*" >&2; tail -5 "$w/log.txt" >&2; exit 1; fi
}
now() { date +%s.%N; }
may() { "$g" "$@" >"$w/last.txt" 2>&1 || true; cat "$w/last.txt" >>"$w/log.txt"; }  # a step that may fail
picture() {  # picture NAME before|after VIEW MESH...
  [ "$pictures" = 1 ] || return 0
  local name=$1 which=$2 view=$3 f; shift 3
  for f in "$@"; do [ -f "$f" ] || return 0; done  # a failed step has no result to draw
  q render "$@" -o "$out/${name}_$which.png" --view "$view" --size "$size"
}
# json_field FILE KEY: a number or true/false from graft's JSON
json_field() { grep -o "\"$2\": *[^,}]*" "$1" | head -1 | sed 's/.*: *//'; }
crossings_of() {  # the sum of the crossing face pairs of the given meshes
  local sum=0 f n
  for f in "$@"; do
    q info "$f" --self-intersections --json "$w/si.json"
    n=$(json_field "$w/si.json" self_intersections); sum=$((sum + n))
  done
  echo "$sum"
}
measure() {  # measure NAME RESULT SECONDS INPUT...: one line of figures.tsv
  local name=$1 file=$2 secs=$3; shift 3
  if [ ! -f "$file" ]; then  # the step failed: a result too
    printf '%s\tfailed\t-\t-\t-\t-\t%.2f\n' "$name" "$secs" >>"$out/figures.tsv"
    echo "gallery: $name: failed ($(grep -h '^status\|error' "$w/last.txt" | tail -1))"; return 0
  fi
  q info "$file" --self-intersections --json "$w/$name.info.json"
  local j=$w/$name.info.json inputs
  inputs=$(crossings_of "$@")
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%.2f\n' "$name" "$(json_field "$j" closed)" "$(json_field "$j" components)" \
    "$(json_field "$j" border_edges)" "$(json_field "$j" self_intersections)" "$inputs" "$secs" >>"$out/figures.tsv"
  echo "gallery: $name: closed $(json_field "$j" closed), pieces $(json_field "$j" components), border edges $(json_field "$j" border_edges), crossings $(json_field "$j" self_intersections) (inputs $inputs), $secs s"
}
elapsed() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.2f", b - a }'; }
run_scene() {  # run_scene SCENE.json: copied into the work folder, which its paths are relative to
  sed -e "s|@DATA@|$data|g" "$scenes/$1" >"$w/$1"
  q run "$w/$1" --json "$w/${1%.json}.report.json"
}

# --- Composition paper -------------------------------------------------------------------
# Fig. 1, the centaur: the man's upper body (above his waist) stood in the cow's back; kept:
# his torso, the cow's hind half and legs; the minimal cut decides the rest.
man_move="rotate:1,0,0,-90;rotate:0,1,0,90;scale:0.7;translate:0.15,0.16,0"
q transform "$data/man.off" -t "$man_move" -o "$w/man_placed.off"
q select "$data/cow.off" --select "box:-0.6,-0.4,-0.3,0.1,0.4,0.3" --faces-out "$w/cow_hind.txt"
q select "$data/cow.off" --select "box:-0.6,-0.4,-0.3,0.6,-0.15,0.3" --faces-out "$w/cow_legs.txt"
sort -n -u "$w/cow_hind.txt" "$w/cow_legs.txt" >"$w/cow_keep.txt"
t0=$(now)
q compose "$data/man.off" "$data/cow.off" --keep-a "box:-1,-1,0.1,1,1,1" --keep-b "faces:$w/cow_keep.txt" \
  --move-a "$man_move" --resolution 96 -o "$w/centaur.ply"
measure c1_centaur "$w/centaur.ply" "$(elapsed "$t0")" "$data/man.off" "$data/cow.off"
picture c1_centaur before front "$w/man_placed.off" "$data/cow.off"
picture c1_centaur after front "$w/centaur.ply"

# A bust for Figs. 5 and 6 (head.off: the face looks along -x, y up), scaled by 1/20 to a
# diagonal of 1.2: at its own scale (diagonal 24) the database search finds no match today
# (issue 15). The database folder holds the undamaged bust and three other figures (Homer, Nefertiti, a lion head; the mannequin, 50 times larger, wins every search at this scale).
mkdir -p "$w/busts"
q transform "$data/head.off" -t "scale:0.05" -o "$w/busts/bust.off"
for m in nefertiti homer lion-head; do cp "$data/$m.off" "$w/busts/"; done
bust=$w/busts/bust.off

# Fig. 5, restoration: two flaws, a broken (pushed-in) nose and a scar (a dent) on the cheek,
# each restored in its own step from the database (examples/gallery/restore_bust.json).
awk -v op=dent -v where="sphere:-0.3645,0.5535,0,0.05" -v by=0.03,0,0 -f "$mesh_awk" "$bust" >"$w/nose_broken.off"
awk -v op=dent -v where="sphere:-0.236,0.47,-0.132,0.045" -v by=0.012,0,0.012 -f "$mesh_awk" "$w/nose_broken.off" >"$w/flawed_bust.off"
t0=$(now)
run_scene restore_bust.json
measure c5_restored_bust "$w/restored_bust.off" "$(elapsed "$t0")" "$w/flawed_bust.off"
picture c5_restored_bust before front "$w/flawed_bust.off"
picture c5_restored_bust after front "$w/restored_bust.off"

# Fig. 6, hole filling: the bust's nose and the top of its head cut away, both holes filled
# from the database in two steps (examples/gallery/fill_bust.json).
part drop "sphere:-0.3645,0.5535,0,0.07;half:0,1,0,0.81" "$bust" "$w/holed_bust.off"
t0=$(now)
run_scene fill_bust.json
measure c6_filled_bust "$w/filled_bust.off" "$(elapsed "$t0")" "$w/holed_bust.off"
picture c6_filled_bust before iso "$w/holed_bust.off"
picture c6_filled_bust after iso "$w/filled_bust.off"

# Fig. 7, deformation: the man's left forearm bent at the elbow by 45 and by 90 degrees, one
# pair of selections for both (examples/gallery/bend_arm.json); the pictures show the
# original and the two bends side by side.
t0=$(now)
run_scene bend_arm.json
secs=$(elapsed "$t0")
measure c7_arm_bent_45 "$w/arm_45.off" "$secs" "$data/man.off"
measure c7_arm_bent_90 "$w/arm_90.off" "$secs" "$data/man.off"
if [ "$pictures" = 1 ]; then
  q transform "$data/man.off" -t "rotate:1,0,0,-90" -o "$w/man_up.off"
  q transform "$w/arm_45.off" -t "rotate:1,0,0,-90;translate:-0.5,0,0" -o "$w/arm_45_up.off"
  q transform "$w/arm_90.off" -t "rotate:1,0,0,-90;translate:-1,0,0" -o "$w/arm_90_up.off"
  picture c7_arm before front "$w/man_up.off"
  picture c7_arm after front "$w/man_up.off" "$w/arm_45_up.off" "$w/arm_90_up.off"
fi

# Fig. 9, the clipped models left unstitched: the cow's head on the bull (mirrored to face the
# same way), composed without stitching: the two clipped models come out apart, each open
# where the transition surface cut it.
t0=$(now)
q compose "$data/cow.off" "$data/bull.off" --keep-a "box:0.3,-1,-1,1,1,1" --keep-b "box:0,-1,-1,1,1,1" \
  --move-b "mirror:1,0,0" --resolution 64 --no-stitch -o "$w/unstitched.ply"
secs=$(elapsed "$t0")
measure c9_clipped_cow "$w/unstitched.ply_a.off" "$secs" "$data/cow.off"
measure c9_clipped_bull "$w/unstitched.ply_b.off" "$secs" "$data/bull.off"
if [ "$pictures" = 1 ]; then
  q transform "$data/bull.off" -t "mirror:1,0,0" -o "$w/bull_mirrored.off"
  picture c9_unstitched before front "$data/cow.off" "$w/bull_mirrored.off"
  picture c9_unstitched after iso "$w/unstitched.ply_a.off" "$w/unstitched.ply_b.off"
fi

# Fig. 10, multi-step composition: a three-headed cow. Its head is turned left and right by
# deformation, the two are composed (body and left head from one, right head from the
# other), then the original's head is composed in between (examples/gallery/three_heads.json).
t0=$(now)
run_scene three_heads.json
measure c10_three_heads "$w/three_heads.off" "$(elapsed "$t0")" "$data/cow.off"
if [ "$pictures" = 1 ]; then
  picture c10_three_heads before top "$w/cow_left.off" "$w/cow_right.off" "$data/cow.off"
  picture c10_three_heads after iso "$w/three_heads.off"
fi

# --- SnapPaste ----------------------------------------------------------------------------
# Fig. 1, a creature remade from a pasted part: the cow without its head; the camel's head
# and neck, cut loosely, scaled to the cow's open neck and pushed into it, then snapped. (Legs
# are left out: this script's placement, from the centroid of a part, does not turn a leg
# stump's open end the right way, so the legs never overlapped.)
part drop "half:1,0,0,0.3" "$data/cow.off" "$w/cow_host.off"
part keep "box:-1,0.1,0.2,1,1,1" "$data/camel.off" "$w/camel_head.off"
all="box:-9,-9,-9,9,9,9"
paste_on "$(end_of "$all" "$w/cow_host.off")" "$(end_of "$all" "$w/camel_head.off")" 0.3 \
  "$w/camel_head.off" "$w/head_placed.off"
t0=$(now)
may snap "$w/cow_host.off" "$w/head_placed.off" -o "$w/creature.off"
measure s1_creature "$w/creature.off" "$(elapsed "$t0")" "$w/cow_host.off" "$w/head_placed.off"
picture s1_creature before front "$w/cow_host.off" "$w/head_placed.off"
picture s1_creature after front "$w/creature.off"

# Fig. 9, a face replaced: the bust's face cut out, and a face cut loosely (larger) from the
# same bust, enlarged by 3%, turned by 4 degrees and moved, snapped into the hole.
part drop "sphere:-0.33,0.51,0,0.13" "$bust" "$w/faceless.off"
part keep "sphere:-0.33,0.51,0,0.21" "$bust" "$w/face.off"
q transform "$w/face.off" -t "scale:1.02,-0.33,0.51,0;rotate:0,1,0,3,-0.33,0.51,0;translate:0.004,0.004,0.003" -o "$w/face_placed.off"
t0=$(now)
may snap "$w/faceless.off" "$w/face_placed.off" -o "$w/face_replaced.off"
measure s9_face_replaced "$w/face_replaced.off" "$(elapsed "$t0")" "$w/faceless.off" "$w/face_placed.off"
picture s9_face_replaced before side "$w/faceless.off" "$w/face_placed.off"
picture s9_face_replaced after side "$w/face_replaced.off"

# Fig. 10, a part snapped onto a larger surface: the camel's front hump, cut loosely with a
# rim of its back, scaled to 1.4 times a hole opened in the elephant's back and laid over it.
part drop "sphere:0.18,0.5,0.09,0.09" "$data/elephant.off" "$w/elephant_host.off"
part keep "sphere:0,0.489,0.373,0.1" "$data/camel.off" "$w/hump.off"
h=$(end_of "$all" "$w/elephant_host.off")
h=$(echo "$h" | awk '{ $4 = 1.4 * $4; print }')
paste_on "$h" "$(end_of "$all" "$w/hump.off")" 0 "$w/hump.off" "$w/hump_placed.off"
t0=$(now)
may snap "$w/elephant_host.off" "$w/hump_placed.off" -o "$w/humped_elephant.off"
measure s10_onto_surface "$w/humped_elephant.off" "$(elapsed "$t0")" "$w/elephant_host.off" "$w/hump_placed.off"
picture s10_onto_surface before iso "$w/elephant_host.off" "$w/hump_placed.off"
picture s10_onto_surface after iso "$w/humped_elephant.off"

# Fig. 11, several parts into new models: two hand puppets, the hand without its wrist with
# the camel's head and neck, and with the cow's head.
part keep "half:0,0,1,-0.2" "$data/hand.off" "$w/hand.off"
part keep "box:-1,0.1,0.2,1,1,1" "$data/camel.off" "$w/p_camel.off"
part keep "half:1,0,0,0.28" "$data/cow.off" "$w/p_cow.off"
wrist=$(end_of "$all" "$w/hand.off")
paste_on "$wrist" "$(end_of "$all" "$w/p_camel.off")" 0.3 "$w/p_camel.off" "$w/p_camel_placed.off"
paste_on "$wrist" "$(end_of "$all" "$w/p_cow.off")" 0.3 "$w/p_cow.off" "$w/p_cow_placed.off"
t0=$(now)
may snap "$w/hand.off" "$w/p_camel_placed.off" -o "$w/puppet_camel.off"
measure s11_puppet_camel "$w/puppet_camel.off" "$(elapsed "$t0")" "$w/hand.off" "$w/p_camel_placed.off"
t0=$(now)
may snap "$w/hand.off" "$w/p_cow_placed.off" -o "$w/puppet_cow.off"
measure s11_puppet_cow "$w/puppet_cow.off" "$(elapsed "$t0")" "$w/hand.off" "$w/p_cow_placed.off"
if [ "$pictures" = 1 ]; then
  q transform "$w/p_cow_placed.off" -t "translate:1,0,0" -o "$w/p_cow_shifted.off"
  q transform "$w/hand.off" -t "translate:1,0,0" -o "$w/hand_shifted.off"
  q transform "$w/puppet_cow.off" -t "translate:1,0,0" -o "$w/puppet_cow_shifted.off"
  picture s11_puppets before side "$w/hand.off" "$w/p_camel_placed.off" "$w/hand_shifted.off" "$w/p_cow_shifted.off"
  picture s11_puppets after side "$w/puppet_camel.off" "$w/puppet_cow_shifted.off"
fi

# Fig. 12, a part with two boundaries: the top ring of the figure eight (eight.off, genus 2)
# cut off across both of its bars, and a copy cut lower (overlapping both ends), turned by 4
# degrees and moved: both loops snap at once.
part drop "half:0,0,1,0.34" "$data/eight.off" "$w/eight_host.off"
part keep "half:0,0,1,0.2" "$data/eight.off" "$w/eight_arc.off"
q transform "$w/eight_arc.off" -t "rotate:0,1,0,4,0,0,0.3;translate:0.005,0.008,0.01" -o "$w/eight_arc_placed.off"
t0=$(now)
may snap "$w/eight_host.off" "$w/eight_arc_placed.off" -o "$w/eight_snapped.off"
measure s12_two_boundaries "$w/eight_snapped.off" "$(elapsed "$t0")" "$w/eight_host.off" "$w/eight_arc_placed.off"
picture s12_two_boundaries before front "$w/eight_host.off" "$w/eight_arc_placed.off"
picture s12_two_boundaries after front "$w/eight_snapped.off"

{
  echo "| scene | closed | pieces | border edges | crossings | inputs' crossings | time (s) |"
  echo "|---|---|---|---|---|---|---|"
  awk -F'\t' '{ printf "| %s | %s | %s | %s | %s | %s | %s |\n", $1, $2, $3, $4, $5, $6, $7 }' "$out/figures.tsv"
} >"$out/figures.md"
echo "gallery: figures in $out/figures.md, pictures in $out"
