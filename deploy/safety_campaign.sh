#!/usr/bin/env bash
# The safety campaign: skein-sweep over
#   --random-init seeds 1..1000 on paper_arrow and paper_sharp_turn, and
#   skein-scenario V and grid layouts, N = 10, 20, 50 (--gen-n), seeds 1..20 each,
# in safe mode (the default), and a table of the results (campaign.md). The latest table is
# docs/campaigns.md's (and docs/figures/safety_campaign.md, with the CDFs copied to docs/figures/).
# Usage: deploy/safety_campaign.sh [--out DIR] [--jobs J] [--seeds A..B] [--gen-seeds A..B]
#        [--gen-n "N ..."] [--avoidance safe|paper] [--only random|generated]
# Environment: BUILD_DIR (default build). Takes ~45 min on 2 cores.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$here/${BUILD_DIR:-build}/bin"
out=results/safety_campaign jobs=2 seeds=1..1000 gen_seeds=1..20 gen_n="10 20 50" avoidance=safe only=
args="$(printf '%s ' "$@" | sed -E 's/--out [^ ]+ ?//; s/ $//')"  # the title's: what chose the runs
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --gen-seeds) gen_seeds="$2"; shift 2 ;;
    --gen-n) gen_n="$2"; shift 2 ;;
    --avoidance) avoidance="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "safety_campaign.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x "$bin/skein-sweep" ] || { echo "safety_campaign.sh: $bin/skein-sweep missing (run deploy/setup.sh)" >&2; exit 2; }
mkdir -p "$out"
sweep() {  # name, then skein-sweep options
  local name="$1"; shift
  echo "== $name"
  "$bin/skein-sweep" --jobs "$jobs" --avoidance "$avoidance" --out "$out/$name" "$@" || true
}
if [ "$only" != generated ]; then
  for sc in paper_arrow paper_sharp_turn; do
    sweep "$sc" --scenario "$here/deploy/scenarios/$sc.yaml" --seeds "$seeds" --formed-by 150
  done
fi
if [ "$only" != random ]; then
  for layout in v grid; do
    for n in $gen_n; do
      sweep "${layout}_n$n" --scenario "$here/deploy/scenarios/paper_arrow.yaml" --generate "$layout" \
        --uavs "$n" --seeds "$gen_seeds"
    done
  done
fi
python3 - "$out" "$avoidance" "$args" <<'EOF'
import json, os, sys
out, avoidance, args = sys.argv[1], sys.argv[2], sys.argv[3]
rows = []
for name in sorted(os.listdir(out)):
    f = os.path.join(out, name, "sweep.json")
    if not os.path.isfile(f):
        continue
    t = json.load(open(f))
    ws = t["worst_by_min_separation"][0] if t["worst_by_min_separation"] else {}
    rows.append((name, t["runs"], t["failed_runs"], t["runs_with_collisions"], t["runs_with_incursions"],
                 t["runs_all_formed_by"], t["formed_by_s"], t["runs_not_formed"],
                 ws.get("min_separation_m"), ws.get("seed"), t["solver_failures"],
                 t.get("time_bound_hits")))
# The notes under the table, from each sweep's sweep.csv: when the last UAV formed, the late and
# never-formed seeds, the least obstacle clearance (all continuous-time figures).
import csv, datetime
def runs_of(name):
    return list(csv.DictReader(open(os.path.join(out, name, "sweep.csv"))))
notes = []
names = [r[0] for r in rows]
random = [n for n in names if n.startswith("paper_")]
generated = [n for n in names if not n.startswith("paper_")]
def formed_by_end(name):
    rs = runs_of(name)
    return [float(r["formation_time_s"]) for r in rs if r["formation_time_s"]], rs
for n in random:
    times, rs = formed_by_end(n)
    never = [r["seed"] for r in rs if not r["formation_time_s"]]
    late = [r["seed"] for r in rs if r["formation_time_s"] and float(r["formation_time_s"]) > 150]
    notes.append("%s: %d formed by the end%s%s." % (n, len(times),
                 ", never " + ", ".join(never) if never else "",
                 ", late by 150 s " + ", ".join(late) if late else ""))
if generated:
    last = ["%s %g s" % (n, max(formed_by_end(n)[0])) for n in generated if formed_by_end(n)[0]]
    notes.append("Last UAV formed (generated, latest run): " + ", ".join(last) + ".")
    for n in generated:
        never = [r["seed"] for r in runs_of(n) if not r["formation_time_s"]]
        if never:
            notes.append("%s: not all formed by the end in %d runs (seeds %s%s)." % (
                n, len(never), ", ".join(never[:10]), ", ..." if len(never) > 10 else ""))
clear = min((float(r["min_clearance_m"]), n, r["seed"]) for n in names for r in runs_of(n) if r["min_clearance_m"])
notes.append("Least obstacle clearance %.1f m (%s seed %s). Continuous time throughout." % clear)
with open(os.path.join(out, "campaign.md"), "w") as f:
    f.write("# Safety campaign: deploy/safety_campaign.sh%s, %s mode, %s\n\n"
            % ((" " + args) if args else "", avoidance, datetime.date.today().isoformat()))
    f.write("| campaign | runs | failed | with collisions | with incursions | all formed by | never all formed | worst min separation (seed) | solver failures | solves stopped by the CPU time bound |\n")
    f.write("|---|---|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        sep = "-" if r[8] is None else "%.1f m (%s)" % (r[8], r[9])
        tb = "-" if r[11] is None else str(r[11])
        f.write("| %s | %d | %d | %d | %d | %d (%g s) | %d | %s | %d | %s |\n" % (r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], sep, r[10], tb))
    f.write("\n" + " ".join(notes) + "\n")
print(open(os.path.join(out, "campaign.md")).read())
EOF
