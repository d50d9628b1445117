#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (unit, scenario and integration).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
"$here/deploy/setup.sh" --with-fuzzers
build_dir="${BUILD_DIR:-build}"
ctest --test-dir "$build_dir" --output-on-failure -j "${JOBS:-2}" "$@"
