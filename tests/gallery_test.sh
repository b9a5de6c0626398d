#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The gallery (docs/gallery.md): runs every scene of scripts/gallery.sh and checks the figures
# measured on each result (closed, pieces, border edges, crossing face pairs, the inputs'
# crossings) against tests/gallery_expected.tsv. Several rows record today's state where it
# is bad (open borders, several pieces, new crossings, see docs/gallery.md): the test fails
# on any change, a regression or an improvement; after an improvement, update the expected
# figures and the gallery together.
# usage: gallery_test.sh GRAFT_BINARY SAMPLE_DIR SCRATCH_DIR
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
graft=$1 data=$2 tmp=$3
rm -rf "$tmp" && mkdir -p "$tmp"
if ! bash "$here/scripts/gallery.sh" "$graft" "$data" "$tmp" --no-pictures >"$tmp/gallery.out" 2>&1; then
  echo "FAIL: scripts/gallery.sh did not run through:"; tail -20 "$tmp/gallery.out"; exit 1
fi
cut -f1-6 "$tmp/figures.tsv" >"$tmp/measured.tsv"
if diff -u "$here/tests/gallery_expected.tsv" "$tmp/measured.tsv"; then
  echo "gallery: $(wc -l <"$tmp/measured.tsv") results as expected"
  exit 0
fi
echo "FAIL: the gallery's figures changed (columns: scene, closed, pieces, border edges, crossings, inputs' crossings)"
exit 1
