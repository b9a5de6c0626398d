#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The bad-input catalogue: broken files (made here) in every mesh slot of every subcommand,
# meshes that read but are degenerate, and bad options. Each case runs under run_limited and
# must end within its time limit, by an exit (no signal), with its peak memory under a bound;
# a refusal is exit 1 and one line "graft: error: ..." naming the file or the option, and
# leaves nothing in the output folder; no case changes an input file.
# usage: bad_inputs.sh GRAFT RUN_LIMITED SAMPLE_DIR SCRATCH_DIR
set -u
graft=$1 runner=$2 data=$3 tmp=$4
rm -rf "$tmp" && mkdir -p "$tmp/in" "$tmp/out" "$tmp/in/db"
in=$tmp/in out=$tmp/out
passed=0 failed=0 cases=0
ko() { failed=$((failed + 1)); echo "FAIL: $*"; }

# --- the inputs -------------------------------------------------------------------------------
cp "$data/sphere.off" "$in/good.off"
cp "$data/small_cube.off" "$in/db/cube.off"
camel=$(cat "$data/camel.off")
mk() { printf "$2" >"$in/$1"; }
mk empty.off ''
head -c 3000 /dev/urandom >"$in/garbage.off"
for e in obj ply stl; do cp "$in/garbage.off" "$in/garbage.$e"; done
head -c 2000 /dev/zero >"$in/zeros.off"
printf '%s' "${camel:0:200000}" >"$in/truncated.off"
mk points_only.off 'OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n'
mk index.off 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n'
mk nan.off 'OFF\n3 1 0\n0 0 0\nnan 1 0\n0 1 0\n3 0 1 2\n'
mk inf.obj 'v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n'
mk far.off 'OFF\n3 1 0\n0 0 0\n1e19 0 0\n0 1 0\n3 0 1 2\n'
mk huge_counts.off 'OFF\n2000000000 2000000000 0\n0 0 0\n'
mk corner_bomb.off 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2000000000 0 1 2\n'
mk negative.off 'OFF\n-3 1 0\n0 0 0\n'
mk fraction.off 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n'
mk degenerate.off 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 1\n'
mk off_binary.off 'OFF BINARY\n\377\377\377\377\0\0\0\1'
mk words.off 'OFF\nthree one zero\n'
mk json.off '{"steps": []}\n'
mk zero_index.obj 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n'
mk twisted.obj 'v 1 -1 1\nv -1 -1 -1\nv 1 1 1\nv 1 1 -1\nv -1 -1 1\nf 1 2 3 4 5\n'
mk words.obj '# nothing\nhello world\n'
mk list_bomb.ply 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n2000000000 0 1 2\n'
mk negative_element.ply 'ply\nformat ascii 1.0\nelement vertex -1\nproperty float x\nend_header\n0\n'
mk property_first.ply 'ply\nformat ascii 1.0\nproperty list uchar int vertex_indices\nend_header\n3 0 1 2\n'
mk huge_element.ply 'ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nend_header\n'
head -c 80 /dev/zero >"$in/short.stl"; printf '\012\0\0\0' >>"$in/short.stl"
mk points.xyz '0 0 0\n1 0 0\n'
mkdir -p "$in/folder.off"
bad_files=(empty.off garbage.off garbage.obj garbage.ply garbage.stl zeros.off truncated.off points_only.off index.off
  nan.off inf.obj far.off huge_counts.off corner_bomb.off negative.off fraction.off degenerate.off off_binary.off
  words.off json.off zero_index.obj twisted.obj words.obj list_bomb.ply negative_element.ply property_first.ply
  huge_element.ply short.stl points.xyz folder.off missing.off)

# Meshes that read but are degenerate for some operations.
mk triangle.off 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n'
awk 'BEGIN { n = 40; printf "OFF\n%d %d 0\n", 2 * (n + 1), 2 * n
  for (i = 0; i <= n; i++) printf "%d 0 0\n%d 1 0\n", i, i
  for (i = 0; i < n; i++) printf "3 %d %d %d\n3 %d %d %d\n", 2*i, 2*i+2, 2*i+1, 2*i+1, 2*i+2, 2*i+3 }' >"$in/strip.off"
mk collinear.off 'OFF\n4 2 0\n0 0 0\n1 0 0\n2 0 0\n3 0 0\n3 0 1 2\n3 1 2 3\n'
mk fin.off 'OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n'
mk bowtie.off 'OFF\n5 2 0\n0 0 0\n1 1 0\n1 -1 0\n-1 1 0\n-1 -1 0\n3 0 1 2\n3 0 3 4\n'
cp "$data/tetrahedron.off" "$in/tetrahedron.off"
cp "$data/octahedron.off" "$in/octahedron.off"
awk 'NR <= 2 || NF != 3 { print; next } { printf "%.17g %.17g %.17g\n", $1 * 1e17, $2 * 1e17, $3 * 1e17 }' \
  "$data/small_cube.off" >"$in/huge_cube.off"
odd_meshes=(triangle.off strip.off collinear.off fin.off bowtie.off tetrahedron.off octahedron.off huge_cube.off)

# The baseline memory: graft reading a small good mesh.
"$runner" 60 "$tmp/report" "$graft" info "$in/good.off" >/dev/null 2>&1
base_kb=$(sed -n 's/.*rss_kb=\([0-9]*\).*/\1/p' "$tmp/report")
[ -n "$base_kb" ] || { echo "FAIL: the baseline run did not report its memory"; exit 1; }
md5() { find "$in" -type f -exec md5sum {} + | sort; }
md5 >"$tmp/inputs.md5"

# run_case NAME KIND HINT ARGS...: KIND refused (exit 1), refused_in_step (exit 3, a scene's
# step) or answered (exit 0, 1, 3 or 4; exit 1 as a refusal); HINT must be in the message.
run_case() {
  local name=$1 kind=$2 hint=$3; shift 3
  cases=$((cases + 1))
  rm -rf "${out:?}"/* "$out"/.[!.]* 2>/dev/null
  local r
  "$runner" 120 "$tmp/report" "$graft" "$@" 2>"$tmp/err" >"$tmp/stdout"
  r=$(cat "$tmp/report")
  local how=${r%% *} kb
  kb=$(echo "$r" | sed -n 's/.*rss_kb=\([0-9]*\).*/\1/p')
  local bytes=0 f
  for f in "$@"; do [ -f "$f" ] && bytes=$((bytes + $(stat -c %s "$f"))); done
  local ok=1
  case $how in
    timeout) ko "$name: no answer within 120 s (graft $*)"; ok=0 ;;
    signal=*) ko "$name: killed by ${how#signal=} (graft $*)"; ok=0 ;;
  esac
  if [ $ok = 1 ]; then
    local code=${how#exit=}
    case $kind in
      refused) [ "$code" = 1 ] || { ko "$name: exit $code, expected 1 (graft $*)"; ok=0; } ;;
      refused_in_step) [ "$code" = 3 ] || { ko "$name: exit $code, expected 3 (graft $*)"; ok=0; } ;;
      answered) case $code in 0 | 1 | 3 | 4) ;; *) ko "$name: exit $code (graft $*)"; ok=0 ;; esac ;;
    esac
    if [ $ok = 1 ] && [ "$code" = 1 ]; then
      if [ "$(wc -l <"$tmp/err")" -ne 1 ] || ! grep -q '^graft: error: ' "$tmp/err"; then
        ko "$name: not one 'graft: error:' line:"; sed 's/^/  /' "$tmp/err" | head -3; ok=0
      elif [ -n "$hint" ] && ! grep -qF -- "$hint" "$tmp/err"; then
        ko "$name: '$hint' not in: $(cat "$tmp/err")"; ok=0
      elif [ "$(wc -c <"$tmp/err")" -gt 600 ]; then
        ko "$name: a message of $(wc -c <"$tmp/err") bytes"; ok=0
      fi
      if [ -n "$(ls -A "$out")" ]; then ko "$name: a refused run left $(ls -A "$out" | head -3 | tr '\n' ' ')"; ok=0; fi
    fi
    if [ "$kind" = refused_in_step ] && ! grep -qF -- "$hint" "$tmp/err"; then
      ko "$name: '$hint' not in: $(cat "$tmp/err")"; ok=0
    fi
    # Memory: the baseline, plus four times what was read, plus 64 MB for the work itself.
    local limit=$((base_kb + 4 * bytes / 1024 + 65536))
    if [ -n "$kb" ] && [ "$kb" -gt "$limit" ]; then ko "$name: $kb kB of memory (limit $limit kB)"; ok=0; fi
  fi
  if ls -A "$in" | grep -q 'graft-tmp' || ls -A "$out" 2>/dev/null | grep -q 'graft-tmp'; then
    ko "$name: a temporary file was left"; ok=0
  fi
  [ $ok = 1 ] && passed=$((passed + 1))
}

G=$in/good.off
box_a=box:-9,-9,-9,0,9,9 box_b=box:0,-9,-9,9,9,9
# Every mesh slot of every subcommand, with a bad file in it.
slots() {  # slots KIND FILE HINT
  local kind=$1 x=$2 hint=$3 n
  n=$(basename "$x")
  run_case "info/$n" "$kind" "$hint" info "$x"
  run_case "info-json/$n" "$kind" "$hint" info "$x" --json "$out/x.json"
  run_case "render/$n" "$kind" "$hint" render "$x" -o "$out/x.png"
  run_case "render-second/$n" "$kind" "$hint" render "$G" "$x" -o "$out/x.png"
  run_case "select/$n" "$kind" "$hint" select "$x" --select box:-1,-1,-1,1,1,1 -o "$out/x.off"
  run_case "transform/$n" "$kind" "$hint" transform "$x" -t scale:2 -o "$out/x.off"
  run_case "align-a/$n" "$kind" "$hint" align "$x" "$G" -o "$out/x.off"
  run_case "align-b/$n" "$kind" "$hint" align "$G" "$x" -o "$out/x.off"
  run_case "compose-a/$n" "$kind" "$hint" compose "$x" "$G" --keep-a $box_a --keep-b $box_b -o "$out/x.off"
  run_case "compose-b/$n" "$kind" "$hint" compose "$G" "$x" --keep-a $box_a --keep-b $box_b -o "$out/x.off"
  run_case "cut/$n" "$kind" "$hint" cut "$x" --stroke "0,0,0 1,0,0 1,1,0" -o "$out/x"
  run_case "snap-a/$n" "$kind" "$hint" snap "$x" "$G" -o "$out/x.off"
  run_case "snap-b/$n" "$kind" "$hint" snap "$G" "$x" -o "$out/x.off"
  run_case "fill-hole/$n" "$kind" "$hint" fill-hole "$x" --box 0,0,0,1,1,1 --database "$in/db" -o "$out/x.off" --no-cache
  run_case "restore/$n" "$kind" "$hint" restore "$x" --box 0,0,0,1,1,1 --database "$in/db" -o "$out/x.off" --no-cache
  run_case "deform/$n" "$kind" "$hint" deform "$x" --keep-fixed box:-9,-9,-9,-0.2,9,9 --keep-moved box:0.2,-9,-9,9,9,9 \
    --move rotate:0,0,1,10 -o "$out/x.off"
}
for f in "${bad_files[@]}"; do
  slots refused "$in/$f" "$f"
  # In a scene: the load step fails as it runs (exit 3), naming the file.
  printf '{"steps": [{"op": "load", "file": "%s", "as": "m"}, {"op": "save", "mesh": "m", "file": "%s"}]}\n' \
    "$in/$f" "$out/x.off" >"$tmp/scene.json"
  run_case "run/$f" refused_in_step "$f" run "$tmp/scene.json"
  # In a database folder.
  rm -rf "$tmp/baddb" && mkdir -p "$tmp/baddb" && cp "$in/db/cube.off" "$tmp/baddb/"
  if [ -e "$in/$f" ] && [ "$f" != folder.off ] && [ "$f" != points.xyz ]; then
    cp "$in/$f" "$tmp/baddb/"
    run_case "database/$f" refused "$f" fill-hole "$G" --box 0,0,0,1,1,1 --database "$tmp/baddb" -o "$out/x.off" --no-cache
  fi
done
# Degenerate meshes: any answer, never a crash or a hang; segment: selections on each.
for f in "${odd_meshes[@]}"; do
  slots answered "$in/$f" ""
  run_case "select-segment/$f" answered "" select "$in/$f" --select segment:0,0,0 -o "$out/x.off"
  run_case "align-segment/$f" answered "" align "$in/$f" "$G" --part-a segment:0,0,0 -o "$out/x.off"
  run_case "deform-segment/$f" answered "" deform "$in/$f" --keep-fixed segment:0,0,0 --keep-moved box:0.2,-9,-9,9,9,9 \
    --move rotate:0,0,1,10 -o "$out/x.off"
done

# Bad options: refused before any work, naming the option or the value.
C=$data/camel.off
opt() { run_case "option/$1" refused "$2" "${@:3}"; }
opt no-subcommand "graft --help"
opt unknown-subcommand "graft --help" frobnicate
opt info-no-mesh "MESH" info
opt info-unknown-flag "--frob" info "$G" --frob
opt select-kind "unknown kind 'cube'" select "$G" --select cube:1,2,3
opt select-numbers "box:x0,y0,z0,x1,y1,z1" select "$G" --select box:1,2,3
opt select-inverted "the box is inverted" select "$G" --select box:1,1,1,0,0,0
opt select-nan "not a finite number" select "$G" --select sphere:0,0,0,nan
opt select-radius "radius must be positive" select "$G" --select sphere:0,0,0,-1
opt select-no-faces "selects no face" select "$G" --select sphere:100,100,100,0.1
opt select-face-list "nowhere.txt" select "$G" --select faces:"$in/nowhere.txt"
opt transform-numbers "translate:x,y,z" transform "$G" -t translate:1,2 -o "$out/x.off"
opt transform-kind "unknown kind 'spin'" transform "$G" -t spin:1 -o "$out/x.off"
opt transform-overflow "overflows" transform "$G" -t "translate:1e308,0,0;translate:1e308,0,0" -o "$out/x.off"
opt transform-zero-scale "non-zero" transform "$G" -t scale:0 -o "$out/x.off"
opt transform-far "1e18" transform "$G" -t translate:1e200,0,0 -o "$out/x.off"
opt transform-long "..." transform "$G" -t "translate:1,2,$(printf '7%.0s' $(seq 1 3000))x" -o "$out/x.off"
opt transform-no-output "--output" transform "$G" -t scale:2
opt output-is-input "refusing to write over the input" transform "$G" -t scale:2 -o "$G"
opt outputs-twice "named as two outputs" transform "$G" -t scale:2 -o "$out/x.off" --json "$out/x.off"
opt output-folder "is a folder" transform "$G" -t scale:2 -o "$out"
opt output-missing-folder "does not exist" transform "$G" -t scale:2 -o "$out/x.off" --json "$out/no/x.json"
opt output-format "cannot write the format" transform "$G" -t scale:2 -o "$out/x.stl"
opt render-view "diagonal" render "$G" -o "$out/x.png" --view diagonal
opt render-jpg "x.jpg" render "$G" -o "$out/x.jpg"
opt compose-resolution "--resolution" compose "$C" "$C" --keep-a $box_a --keep-b $box_b --resolution 0 -o "$out/x.off"
opt compose-voxel "--voxel-size" compose "$C" "$C" --keep-a $box_a --keep-b $box_b --voxel-size nan -o "$out/x.off"
opt compose-smooth "--smooth" compose "$C" "$C" --keep-a $box_a --keep-b $box_b --smooth -1 -o "$out/x.off"
opt compose-keep "box:x0,y0,z0,x1,y1,z1" compose "$C" "$C" --keep-a box:1 --keep-b $box_b -o "$out/x.off"
opt compose-twice "named as two outputs" compose "$C" "$C" --keep-a $box_a --keep-b $box_b -o "$out/x.off" \
  --surface-out "$out/./x.off"
opt cut-point "is not a point" cut "$C" --stroke "1,2 3,4,5" -o "$out/x"
opt cut-width "--width" cut "$C" --stroke "0,0,0 1,0,0" --width abc -o "$out/x"
opt cut-format "--format" cut "$C" --stroke "0,0,0 1,0,0" --format stl -o "$out/x"
opt snap-elasticity "--elasticity" snap "$G" "$G" --elasticity abc -o "$out/x.off"
opt snap-iterations "--iterations" snap "$G" "$G" --iterations x -o "$out/x.off"
opt snap-weights "weights" snap "$G" "$G" --weights 1,2 -o "$out/x.off"
opt fill-box "x0,y0,z0,x1,y1,z1" fill-hole "$G" --box 1,2,3 --database "$in/db" -o "$out/x.off"
opt fill-database "nowhere" fill-hole "$G" --box 0,0,0,1,1,1 --database "$in/nowhere" -o "$out/x.off"
opt deform-mirror "mirrors" deform "$C" --keep-fixed $box_a --keep-moved $box_b --move mirror:1,0,0 -o "$out/x.off"
opt deform-move "translate:x,y,z" deform "$C" --keep-fixed $box_a --keep-moved $box_b --move translate:1 -o "$out/x.off"
printf '{"steps": [' >"$tmp/not_json.json"
opt run-not-json "not valid JSON" run "$tmp/not_json.json"
printf '{"steps": [{"op": "load", "file": "%s", "as": "m"}, {"op": "save", "mesh": "n", "file": "%s"}]}\n' \
  "$G" "$out/x.off" >"$tmp/unknown_mesh.json"
opt run-unknown-mesh "no mesh named 'n'" run "$tmp/unknown_mesh.json"
printf '{"steps": [{"op": "load", "fiel": "%s"}]}\n' "$G" >"$tmp/typo.json"
opt run-typo 'unknown field "fiel"' run "$tmp/typo.json"
opt run-missing "nowhere.json" run "$tmp/nowhere.json"

md5 >"$tmp/inputs_after.md5"
if cmp -s "$tmp/inputs.md5" "$tmp/inputs_after.md5"; then passed=$((passed + 1)); else
  ko "an input file changed:"; diff "$tmp/inputs.md5" "$tmp/inputs_after.md5" | head -5
fi
echo "bad_inputs: $cases cases, $passed passed, $failed failed"
[ "$failed" -eq 0 ]
