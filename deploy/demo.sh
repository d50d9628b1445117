#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job: the distributed system on one machine.
# skein-ground --spawn starts one skein-agent process per UAV, all over loopback Fast DDS.
# Usage: deploy/demo.sh [--scenario FILE] [--qos FILE] [--clock lockstep|realtime]
#                       [--time-scale X] [--out DIR] [--domain D] [--inprocess]
#   --inprocess runs the same scenario in one process (skein-sim) instead.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
scenario="deploy/scenarios/paper_arrow.yaml"
qos="deploy/qos/paper_delay.xml"
clock="lockstep"
time_scale=""
out="results/demo"
domain="42"
inprocess=0
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenario="$2"; shift 2 ;;
    --qos) qos="$2"; shift 2 ;;
    --clock) clock="$2"; shift 2 ;;
    --time-scale) time_scale="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --inprocess) inprocess=1; shift ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    *) echo "demo: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
"$here/deploy/setup.sh"
bin="${BUILD_DIR:-build}/bin"
if [ "$inprocess" = 1 ]; then
  "$bin/skein-sim" --scenario "$scenario" --qos "$qos" --out "$out"
else
  extra=()
  [ -n "$time_scale" ] && extra+=(--time-scale "$time_scale")
  "$bin/skein-ground" --spawn --scenario "$scenario" --qos "$qos" --clock "$clock" \
    --dds deploy/dds/loopback.xml --domain "$domain" --out "$out" "${extra[@]}"
fi
echo
echo "demo: results are in $out/ (log.csv, summary.json, report.md, plots/)"
