#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Runs a libFuzzer target (built with clang, AddressSanitizer and UndefinedBehaviorSanitizer in
# ./build-fuzz) for SECONDS, from a corpus seeded with the sample meshes and tests/fuzz/seeds.
#   usage: scripts/fuzz.sh TARGET|all SECONDS
#   TARGET: read_off read_obj read_ply read_stl selection transform scene
# A finding (a crash, a sanitizer report, an input slower than 10 s, over 2 GB of memory or
# one allocation over 256 MB) is kept in build-fuzz/findings/TARGET/ and fails the run (exit 1).
# Reproduce one with: build-fuzz/fuzz_TARGET build-fuzz/findings/TARGET/crash-...
# Needs clang and libclang-rt-14-dev (scripts/install-deps.sh installs them).
set -euo pipefail
cd "$(dirname "$0")/.."
targets=(read_off read_obj read_ply read_stl selection transform scene)
if [ $# -ne 2 ] || ! [[ $2 =~ ^[0-9]+$ ]] || [ "$2" -lt 1 ]; then
  echo "usage: scripts/fuzz.sh TARGET|all SECONDS (TARGET: ${targets[*]})" >&2
  exit 2
fi
want=$1 seconds=$2
if [ "$want" = all ]; then run=("${targets[@]}"); else
  case " ${targets[*]} " in *" $want "*) run=("$want") ;; *)
    echo "fuzz.sh: unknown target '$want' (the targets: ${targets[*]})" >&2; exit 2 ;; esac
fi
command -v clang++ >/dev/null 2>&1 || { echo "fuzz.sh: clang++ is missing: run scripts/install-deps.sh" >&2; exit 1; }

out=build-fuzz
generator=()
command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
[ -f "$out/CMakeCache.txt" ] || cmake -S tests/fuzz -B "$out" "${generator[@]}" -DCMAKE_CXX_COMPILER=clang++ >/dev/null
cmake --build "$out" --parallel "$(nproc 2>/dev/null || echo 2)" --target "${run[@]/#/fuzz_}"

# Seeds: small sample meshes of each format (OBJ ones written from OFF triangles here).
data=$out/data
if [ ! -d "$data/meshes" ]; then
  mkdir -p "$data"
  tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C "$data" --strip-components=1 data/meshes
fi
seed_meshes() {  # seed_meshes FORMAT DIR
  local format=$1 dir=$2 f n=0
  mkdir -p "$dir"
  for f in "$data"/meshes/*; do
    [ "$(stat -c %s "$f")" -le 20000 ] || continue
    case $format:$f in
      off:*.off | ply:*.ply | stl:*.stl) cp "$f" "$dir/" ;;
      obj:*.off) awk 'NR == 1 { next } NR == 2 { nv = $1; next }
                      /^[ \t]*(#|$)/ { next }
                      k < nv { print "v", $1, $2, $3; k++; next }
                      { s = "f"; for (i = 2; i <= $1 + 1; i++) s = s " " ($i + 1); print s }' "$f" \
                   >"$dir/$(basename "${f%.off}").obj" ;;
      *) continue ;;
    esac
    n=$((n + 1))
  done
  # Written here, not found in the data set: the bad files of the tests' catalogue come from
  # the fuzzer's own mutations of these.
  case $format in
    stl) printf 'solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n' >"$dir/made.stl" ;;
    ply) printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' >"$dir/made.ply" ;;
  esac
}

status=0
for t in "${run[@]}"; do
  corpus=$out/corpus/$t findings=$out/findings/$t
  mkdir -p "$corpus" "$findings"
  case $t in
    read_*) seeds=$out/seeds/$t; [ -d "$seeds" ] || seed_meshes "${t#read_}" "$seeds"; dict=tests/fuzz/dict/mesh.dict ;;
    *) seeds=tests/fuzz/seeds/$t; dict=tests/fuzz/dict/$t.dict ;;
  esac
  echo "fuzz.sh: $t for ${seconds} s"
  if ! "$out/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=256 \
       -max_len=65536 -dict="$dict" -artifact_prefix="$findings/" -print_final_stats=1 \
       "$corpus" "$seeds" >"$out/$t.log" 2>&1; then
    echo "fuzz.sh: $t found a fault (kept in $findings/):" >&2
    grep -E "ERROR|SUMMARY|runtime error|abort|Test unit written" "$out/$t.log" | head -20 >&2 || true
    status=1
  else
    grep -E "stat::number_of_executed_units|cov:" "$out/$t.log" | tail -2 | sed 's/^/  /' || true
  fi
done
exit $status
