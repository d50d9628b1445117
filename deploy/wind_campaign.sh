#!/usr/bin/env bash
# What wind, gusts and measurement noise do to each mode (issue 28): skein-sweep --random-init
# over paper_arrow in safe and paper mode, under each world of WORLDS (skein-sim --disturbance),
# and DIR/wind.json, the table's data: per mode and world the runs, the collision and incursion
# runs and worst separation and clearance (continuous time), the runs in which every UAV formed,
# and the formation error (RMS over the UAVs' distance_error_m, median and worst run) on the
# last straight leg (180-200 s, after the turn) and in the turn once settled (130-175 s). tools/docs_tables.py --import wind
# DIR/wind.json puts it into docs/campaigns.md.
# Usage: deploy/wind_campaign.sh [--out DIR] [--jobs J] [--seeds A..B] [--modes "safe paper"]
#        [--no-run] (only the table, from the runs already in DIR)
# Environment: BUILD_DIR (default build). Takes ~4 min on 2 cores (both modes, 50 seeds).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$here/${BUILD_DIR:-build}/bin"
name=wind_campaign.sh help_to=11 out=results/wind_campaign seeds=1..50 no_run_ok=1
. "$here/deploy/campaign_args.sh" "$@"
# name|disturbance section (a YAML flow map)
worlds=(
  "none|{}"
  "tailwind|{wind_mps: 15, wind_from_deg: 270, turbulence: light}"
  "crosswind|{wind_mps: 15, wind_from_deg: 0, turbulence: light, position_noise_m: 2, heading_noise_deg: 0.5, speed_noise_mps: 0.5}"
  "rough|{wind_mps: 15, wind_from_deg: 225, turbulence: moderate, position_noise_m: 3, heading_noise_deg: 1, speed_noise_mps: 1, tau_v_s: 4, tau_gamma_s: 0.9}"
)
mkdir -p "$out"
for mode in $modes; do
  [ "$fly" -eq 1 ] || break
  for w in "${worlds[@]}"; do
    name="${w%%|*}" section="${w#*|}"
    echo "== $name ($mode): $section"
    rc=0
    "$bin/skein-sweep" --scenario "$here/deploy/scenarios/paper_arrow.yaml" --avoidance "$mode" \
      --disturbance "$section" --seeds "$seeds" --jobs "$jobs" --keep-runs --no-plots \
      --out "$out/${mode}_$name" --quiet || rc=$?
    [ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || [ "$rc" -eq 8 ] || { echo "wind_campaign.sh: $name ($mode) exited $rc" >&2; exit 1; }
  done
done
printf '%s\n' "${worlds[@]}" > "$out/worlds.txt"
python3 - "$out" "$seeds" $modes <<'PY'
import csv, json, math, statistics, sys
out, seeds, modes = sys.argv[1], sys.argv[2], sys.argv[3:]
worlds = [l.rstrip("\n").split("|", 1) for l in open(f"{out}/worlds.txt") if l.strip()]
def rms_error(run_dir, t0, t1):
    vals = [float(r["distance_error_m"]) for r in csv.DictReader(open(f"{run_dir}/log.csv"))
            if t0 <= float(r["t_s"]) < t1]
    return math.sqrt(sum(v * v for v in vals) / len(vals)) if vals else None
rows = []
for mode in modes:
    for name, section in worlds:
        d = f"{out}/{mode}_{name}"
        runs = [r for r in csv.DictReader(open(f"{d}/sweep.csv")) if r["status"] != "failed"]
        def worst(key):
            r = min(runs, key=lambda r: float(r[key]))
            return {"value": float(r[key]), "seed": int(r["seed"])}
        err = {}
        for leg, (t0, t1) in {"straight": (180, 200), "turn": (130, 175)}.items():
            e = [rms_error(f"{d}/runs/{r['seed']}", t0, t1) for r in runs]
            e = [x for x in e if x is not None]
            err[leg] = {"median_m": statistics.median(e), "worst_m": max(e)} if e else None
        rows.append({"mode": mode, "world": name, "disturbance": section, "seeds": seeds,
                     "runs": len(runs),
                     "collision_runs": sum(int(r["collisions"]) > 0 for r in runs),
                     "incursion_runs": sum(int(r["incursions"]) > 0 for r in runs),
                     "worst_separation_m": worst("min_separation_m"),
                     "worst_clearance_m": worst("min_clearance_m"),
                     "formed_runs": sum(r["uavs_formed"] == r["uavs"] for r in runs),
                     "formation_error_rms": err})
json.dump({"worlds": rows}, open(f"{out}/wind.json", "w"), indent=1)
print(f"{out}/wind.json")
PY
