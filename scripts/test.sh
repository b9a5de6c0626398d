#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The test command: installs what is missing, builds everything, runs the whole test suite,
# then each fuzz target for 60 s (scripts/fuzz.sh; GRAFT_FUZZ_SECONDS changes it, 0 skips).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
cd build
ctest --output-on-failure --parallel "$(nproc 2>/dev/null || echo 2)" --timeout 900
cd ..
seconds=${GRAFT_FUZZ_SECONDS:-60}
if ! [[ $seconds =~ ^[0-9]+$ ]]; then
  echo "test.sh: GRAFT_FUZZ_SECONDS must be a whole number of seconds, not '$seconds'" >&2
  exit 2
fi
if [ "$seconds" -gt 0 ]; then bash scripts/fuzz.sh all "$seconds"; fi
