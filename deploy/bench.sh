#!/usr/bin/env bash
# Builds (installing what is missing) and runs the benchmark: prints a table and writes
# bench.json. Usage: deploy/bench.sh [--out FILE] [--tiny] [skein-bench options...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
out="bench.json"
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,3p' "$0"; exit 0 ;;
    *) args+=("$1"); shift ;;
  esac
done
"$here/deploy/setup.sh"
build_dir="${BUILD_DIR:-build}"
"$build_dir/bin/skein-bench" --e2e --scenarios deploy/scenarios --out "$out" "${args[@]}"
# The steps-per-second curve against N (docs/performance.md; its copy is docs/figures/bench_scale.png),
# when gnuplot is there.
dat="${out%.json}_scale.dat"
if command -v gnuplot > /dev/null && [ -s "$dat" ]; then
  gnuplot -e "datafile='$dat'; outfile='${out%.json}_scale.png'" "$here/deploy/bench_scale.gnuplot" &&
    echo "bench: wrote ${out%.json}_scale.png"
fi
