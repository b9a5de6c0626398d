#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The first command: installs what is missing, builds, and runs the main job on CGAL's sample
# meshes, leaving its outputs and pictures in out/demo/.
#
# Today's main job (composition is not there yet): validate the camel and the head, pick the
# camel's head as an SDF segment, place a mirrored copy of the camel beside it, and draw both.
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
set +x
echo
echo "demo: outputs are in $(pwd)/$out (open demo.png; the .ply files open in MeshLab or Blender)"
