#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job: paper_arrow in the in-process
# simulator. Usage: deploy/demo.sh [--scenario FILE] [--out DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
scenario="deploy/scenarios/paper_arrow.yaml"
out="results/demo"
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenario="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,3p' "$0"; exit 0 ;;
    *) echo "demo: unknown option $1" >&2; exit 2 ;;
  esac
done
"$here/deploy/setup.sh"
build_dir="${BUILD_DIR:-build}"
"$build_dir/bin/skein-sim" --scenario "$scenario" --out "$out"
echo
echo "demo: results are in $out/ (log.csv, summary.json)"
