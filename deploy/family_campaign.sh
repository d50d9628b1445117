#!/usr/bin/env bash
# The hard-world campaign (issue 27): skein-sweep --family over large_obstacles, obstacle_field,
# popup, moving, tight_start and head_on, seeds 1..200 each, in safe mode and in paper mode, and
# DIR/families.json, the table's data: per family and mode the runs, the share of starts (and
# map-change states) the start-feasibility test rejected, the collisions and incursions among the
# runs it passed and among all runs, and the worst separation and clearance of the passed runs by
# seed, all in continuous time. tools/docs_tables.py --import families DIR/families.json puts it
# into docs/campaigns.md.
# Usage: deploy/family_campaign.sh [--out DIR] [--jobs J] [--seeds A..B] [--modes "safe paper"]
#        [--families "NAME ..."]
# Environment: BUILD_DIR (default build). Takes ~25 min on 2 cores (both modes, 200 seeds).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$here/${BUILD_DIR:-build}/bin"
name=family_campaign.sh help_to=11 out=results/family_campaign seeds=1..200
families="large_obstacles obstacle_field popup moving tight_start head_on"
campaign_extra() { [ "$1" = --families ] && families="$2"; }
. "$here/deploy/campaign_args.sh" "$@"
mkdir -p "$out"
for mode in $modes; do
  for f in $families; do
    echo "== $f ($mode)"
    rc=0
    "$bin/skein-sweep" --scenario "$here/deploy/scenarios/paper_arrow.yaml" --family "$f" \
      --avoidance "$mode" --seeds "$seeds" --jobs "$jobs" --out "$out/${mode}_$f" --quiet || rc=$?
    # 3 / 8: unsafe runs, reported in the table; anything else but 0 is a failure.
    [ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || [ "$rc" -eq 8 ] || { echo "family_campaign.sh: $f ($mode) exited $rc" >&2; exit 1; }
  done
done
python3 - "$out" "$seeds" $modes -- $families <<'PY'
import csv, json, sys
out, seeds = sys.argv[1], sys.argv[2]
rest = sys.argv[3:]
modes, families = rest[:rest.index("--")], rest[rest.index("--") + 1:]
rows = []
for mode in modes:
    for f in families:
        d = f"{out}/{mode}_{f}"
        runs = list(csv.DictReader(open(f"{d}/sweep.csv")))
        done = [r for r in runs if r["status"] != "failed"]
        passed = [r for r in done if r["feasible"] == "1"]
        def seeds_with(rs, key): return [int(r["seed"]) for r in rs if int(r[key] or 0) > 0]
        def worst(rs, key):
            rs = [r for r in rs if r[key] != ""]  # no clearance without obstacles (head_on)
            if not rs: return None
            r = min(rs, key=lambda r: float(r[key]))
            return {"value": float(r[key]), "seed": int(r["seed"])}
        formed = [r for r in done if r["uavs_formed"] == r["uavs"]]
        rows.append({
            "family": f, "mode": mode, "seeds": seeds, "runs": len(runs), "failed": len(runs) - len(done),
            "rejected": len(done) - len(passed),
            "passed": {"runs": len(passed), "collision_seeds": seeds_with(passed, "collisions"),
                       "incursion_seeds": seeds_with(passed, "incursions"),
                       "worst_separation_m": worst(passed, "min_separation_m"),
                       "worst_clearance_m": worst(passed, "min_clearance_m")},
            "all": {"collision_runs": len(seeds_with(done, "collisions")),
                    "incursion_runs": len(seeds_with(done, "incursions"))},
            "formed_runs": len(formed),
            # Solves the CPU time bound (max_time_s) stopped: where a result could depend on load.
            "time_bound_runs": sum(1 for r in done if int(r.get("time_bound_hits") or 0) > 0),
            "time_bound_hits": sum(int(r.get("time_bound_hits") or 0) for r in done)})
json.dump({"families": rows}, open(f"{out}/families.json", "w"), indent=1)
print(f"family_campaign.sh: {out}/families.json")
PY
