#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The first command: installs what is missing, builds, and runs the main job on CGAL's sample
# meshes, leaving its outputs and pictures in out/demo/.
#
# The main job: minimal-cut compositions of sample meshes: a cow's head onto a bull's body (the
# example program, then the graft command, keeping the voxel labels and the transition
# surface) and a centaur from the man and the cow; before that, the foundation's steps on the
# camel (validate, select, move, draw); after it, the applications (hole filling, a turned
# head, a scene), and SnapPaste's snapping of the puppet.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
out=out/demo
mkdir -p "$out"
g=build/bin/graft
data=build/data/meshes
set -x
"$g" info "$data/camel.off" --json "$out/camel_info.json"
"$g" info "$data/head.off" --json "$out/head_info.json"
build/bin/select_part "$data/camel.off" "$out"
"$g" select "$data/camel.off" --select "segment:0,0.33,0.5" -o "$out/camel_head.ply" --faces-out "$out/camel_head_faces.txt" --json "$out/camel_head.json"
"$g" transform "$out/camel_head.ply" -t "mirror:1,0,0;rotate:0,1,0,180;translate:0.6,0,0" -o "$out/camel_turned.ply" --json "$out/camel_turned.json"
"$g" render "$out/camel_head.ply" "$out/camel_turned.ply" -o "$out/demo.png" --view iso --size 800
build/bin/compose_models "$data/cow.off" "$data/bull.off" "$out/compose" 64
"$g" compose "$data/cow.off" "$data/bull.off" --keep-a "box:0.3,-1,-1,1,1,1" --keep-b "box:0,-1,-1,1,1,1" --move-b "mirror:1,0,0" --resolution 64 -o "$out/cow_head_on_bull.ply" --surface-out "$out/transition_surface.off" --labels-out "$out/voxel_labels.txt" --json "$out/compose.json"
"$g" info "$out/cow_head_on_bull.ply" --self-intersections --json "$out/cow_head_on_bull_info.json"
# A centaur: the man's torso (above his waist) on the cow's hind half and legs.
"$g" select "$data/cow.off" --select "box:-0.6,-0.4,-0.3,0.1,0.4,0.3" --faces-out "$out/cow_hind.txt"
"$g" select "$data/cow.off" --select "box:-0.6,-0.4,-0.3,0.6,-0.15,0.3" --faces-out "$out/cow_legs.txt"
sort -n -u "$out/cow_hind.txt" "$out/cow_legs.txt" >"$out/cow_keep.txt"
"$g" compose "$data/man.off" "$data/cow.off" --keep-a "box:-1,-1,0.1,1,1,1" --keep-b "faces:$out/cow_keep.txt" --move-a "rotate:1,0,0,-90;rotate:0,1,0,90;scale:0.7;translate:0.15,0.16,0" --resolution 96 -o "$out/centaur.ply" --surface-out "$out/centaur_transition_surface.off" --json "$out/centaur.json"
"$g" render "$out/centaur.ply" -o "$out/centaur.png" --view front --size 800
"$g" render "$out/cow_head_on_bull.ply" -o "$out/cow_head_on_bull.png" --view front --size 800
# The applications: a hole in the cow's back filled from a database of sample meshes, the
# cow's head turned (piecewise-rigid deformation), and a scene turning it both ways.
# (exit 4: the patch is written, but its seam has crossing faces today; see the README's limits)
build/bin/fill_hole "$data" "$out/fill_hole" || [ $? -eq 4 ]
"$g" deform "$data/cow.off" --keep-fixed "box:-0.6,-0.4,-0.3,0.1,0.4,0.3" --keep-moved "sphere:0.42,0.17,0,0.12" --move "rotate:0,1,0,35,0.22,0.12,0" -o "$out/cow_head_turned.off" --json "$out/cow_head_turned.json"
"$g" render "$out/cow_head_turned.off" -o "$out/cow_head_turned.png" --view top --size 800
cow=$(cd "$data" && pwd)/cow.off
cat >"$out/scene.json" <<JSON
{"steps": [
  {"op": "load", "file": "$cow", "as": "cow"},
  {"op": "deform", "mesh": "cow", "keep_fixed": "box:-0.6,-0.4,-0.3,0.1,0.4,0.3", "keep_moved": "sphere:0.42,0.17,0,0.12",
   "move": "rotate:0,1,0,-35,0.22,0.12,0", "as": "left"},
  {"op": "save", "mesh": "left", "file": "cow_looks_left.off"},
  {"op": "deform", "mesh": "cow", "keep_fixed": "box:-0.6,-0.4,-0.3,0.1,0.4,0.3", "keep_moved": "sphere:0.42,0.17,0,0.12",
   "move": "rotate:0,1,0,35,0.22,0.12,0", "as": "right"},
  {"op": "save", "mesh": "right", "file": "cow_looks_right.off"}
]}
JSON
"$g" run "$out/scene.json" --json "$out/scene_report.json"
# SnapPaste: the puppet (a camel's head and neck pushed loosely into a hand's open wrist)
# snapped and merged by the example program, then the parts it writes by the graft command.
build/bin/snap_puppet "$data" "$out/snap"
"$g" snap "$out/snap/hand_part.off" "$out/snap/head_part.off" -o "$out/snap/puppet_by_command.ply" --json "$out/snap/snap.json"
set +x
echo
echo "demo: outputs are in $(pwd)/$out (open centaur.png, cow_head_on_bull.png, cow_head_turned.png, fill_hole/filled.png, snap/puppet.png and demo.png; the .ply files open in MeshLab or Blender)"
