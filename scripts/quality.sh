#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The quality scoreboard: installs what is missing, builds, and runs every family of the
# corpus (or `--family NAME`, `--every K` for a sample; any graft_quality option passes
# through) through the graft command. Writes out/quality/report.md, report.json, times.json
# and a picture of every failing case in out/quality/failures/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
exec build/bin/graft_quality --out out/quality "$@"
