#!/usr/bin/env bash
# How much latency, loss and wind each mode tolerates (issue 28): skein-sweep studies over
# paper_arrow --random-init in safe and paper mode. (1) Links: one study of several --qos files in
# a moderate disturbance (wind 10 m/s, moderate turbulence, 2 m position noise): the shipped
# models (ideal, wifi, radio_far, degraded), latency 0.5-3 s (jitter 30 %, no loss) and bursty
# loss 20-50 % (2 s bursts, no latency). (2) Wind: 0-20 m/s with moderate turbulence under
# degraded.xml. (3) The target, safe mode only: 15 m/s, moderate turbulence, degraded.xml over
# --target-seeds of both paper scenarios and the V and grid of 20 UAVs over --fleet-seeds.
# DIR/links.json is the table's data (per mode, series and model: runs, collision and incursion
# runs, worst separation, runs formed by 150 s, steady formation error, prediction error, plans
# lost); tools/docs_tables.py --import links DIR/links.json puts it into docs/campaigns.md.
# Usage: deploy/link_campaign.sh [--out DIR] [--jobs J] [--seeds A..B] [--modes "safe paper"]
#        [--target-seeds A..B] [--fleet-seeds A..B] [--parts "links wind target"]
#        [--no-run] (only the table, from the studies already in DIR)
# Environment: BUILD_DIR (default build). Takes ~35 min on 2 cores (defaults).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="$here/${BUILD_DIR:-build}/bin"
name=link_campaign.sh help_to=15 out=results/link_campaign seeds=1..50 no_run_ok=1
target_seeds=1..200 fleet_seeds=1..20 parts="links wind target"
campaign_extra() {
  case "$1" in
    --target-seeds) target_seeds="$2" ;;
    --fleet-seeds) fleet_seeds="$2" ;;
    --parts) parts="$2" ;;
    *) return 1 ;;
  esac
}
. "$here/deploy/campaign_args.sh" "$@"
has() { case " $parts " in *" $1 "*) return 0 ;; esac; return 1; }
moderate="{wind_mps: 10, wind_from_deg: 225, turbulence: moderate, position_noise_m: 2}"
models="$out/models"
mkdir -p "$models"
# A model file: name, then skein.delay.* key=value pairs (min/max steps 0, seed 1 always).
model() {
  local name=$1; shift
  {
    echo '<?xml version="1.0" encoding="UTF-8" ?>'
    echo "<!-- Skein communication model of deploy/link_campaign.sh: $name -->"
    echo '<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"><profiles>'
    echo '<data_reader profile_name="delay_model"><propertiesPolicy><properties>'
    for kv in min_steps=0 max_steps=0 seed=1 "$@"; do
      echo "<property><name>skein.delay.${kv%%=*}</name><value>${kv#*=}</value></property>"
    done
    echo '</properties></propertiesPolicy></data_reader></profiles></dds>'
  } > "$models/$name.xml"
  cp "$here/deploy/qos/endpoints.xml" "$models/endpoints.xml"
}
for ms in 500 1000 2000 3000; do model "latency_${ms}ms" latency_ms=$ms jitter_ms=$((ms * 3 / 10)); done
for pct in 20 35 50; do model "bursts_${pct}pct" burst_loss=0.$pct burst_s=2; done
link_models=("$here/deploy/qos/ideal.xml" "$here/deploy/qos/wifi.xml" "$here/deploy/qos/radio_far.xml"
             "$here/deploy/qos/degraded.xml" "$models"/latency_{500,1000,2000,3000}ms.xml
             "$models"/bursts_{20,35,50}pct.xml)
winds="0 5 10 15 20"
ok() { [ "$1" -eq 0 ] || [ "$1" -eq 3 ] || [ "$1" -eq 4 ] || [ "$1" -eq 8 ]; }
target="{wind_mps: 15, wind_from_deg: 225, turbulence: moderate}"
for mode in $modes; do
  [ "$fly" -eq 1 ] || break
  if has links; then
    echo "== links ($mode): ${#link_models[@]} models in $moderate"
    rc=0
    "$bin/skein-sweep" --scenario "$here/deploy/scenarios/paper_arrow.yaml" --avoidance "$mode" \
      --disturbance "$moderate" --seeds "$seeds" --jobs "$jobs" --formed-by 150 --quiet \
      --out "$out/${mode}_links" --qos "${link_models[@]}" || rc=$?
    ok "$rc" || { echo "link_campaign.sh: links ($mode) exited $rc" >&2; exit 1; }
  fi
  has wind || continue
  for w in $winds; do
    echo "== wind $w m/s under degraded ($mode)"
    rc=0
    "$bin/skein-sweep" --scenario "$here/deploy/scenarios/paper_arrow.yaml" --avoidance "$mode" \
      --disturbance "{wind_mps: $w, wind_from_deg: 225, turbulence: $([ "$w" -eq 0 ] && echo none || echo moderate)}" \
      --qos "$here/deploy/qos/degraded.xml" --seeds "$seeds" --jobs "$jobs" --formed-by 150 --quiet --no-plots \
      --out "$out/${mode}_wind_$w" || rc=$?
    ok "$rc" || { echo "link_campaign.sh: wind $w ($mode) exited $rc" >&2; exit 1; }
  done
done
# The target (safe mode): both paper scenarios, and generated V and grid formations of 20.
targets=("paper_arrow|--seeds $target_seeds" "paper_sharp_turn|--seeds $target_seeds"
         "v_n20|--generate v --uavs 20 --seeds $fleet_seeds" "grid_n20|--generate grid --uavs 20 --seeds $fleet_seeds")
if [ "$fly" -eq 1 ] && has target; then
  for t in "${targets[@]}"; do
    tname="${t%%|*}" args="${t#*|}" sc=paper_arrow
    [ "$tname" = paper_sharp_turn ] && sc=paper_sharp_turn
    echo "== target $tname (safe): degraded, $target"
    rc=0
    # shellcheck disable=SC2086
    "$bin/skein-sweep" --scenario "$here/deploy/scenarios/$sc.yaml" --avoidance safe $args \
      --disturbance "$target" --qos "$here/deploy/qos/degraded.xml" --jobs "$jobs" --formed-by 150 \
      --quiet --no-plots --out "$out/target_$tname" || rc=$?
    ok "$rc" || { echo "link_campaign.sh: target $tname exited $rc" >&2; exit 1; }
  done
fi
python3 - "$out" "$seeds" "$winds" "$target_seeds" "$fleet_seeds" $modes <<'PY'
import json, os, sys
out, seeds, winds, target_seeds, fleet_seeds, modes = sys.argv[1], sys.argv[2], sys.argv[3].split(), sys.argv[4], sys.argv[5], sys.argv[6:]
def entry(mode, series, model, t, seeds=seeds):
    def g(*keys):
        d = t
        for k in keys:
            d = d.get(k) if isinstance(d, dict) else None
        return d
    runs = t["runs"]
    return {"mode": mode, "series": series, "model": model, "seeds": seeds, "runs": runs,
            "collision_runs": t["runs_with_collisions"], "incursion_runs": t["runs_with_incursions"],
            "worst_separation_m": g("worst_min_separation", "min_separation_m"),
            "worst_separation_seed": g("worst_min_separation", "seed"),
            "formed_by_150_runs": t["runs_all_formed_by"],
            "steady_error_p50_m": g("steady_formation_error_rms_m", "p50"),
            "steady_error_max_m": g("steady_formation_error_rms_m", "max"),
            "prediction_error_p50_m": g("prediction_error_m", "p50_of_runs_p50"),
            "prediction_error_p99_max_m": g("prediction_error_m", "max_of_runs_p99"),
            "plans_lost_per_run": t["plans_lost"] / runs if runs else None}
rows = []
for mode in modes:
    if os.path.exists(f"{out}/{mode}_links/study.json"):
        for m in json.load(open(f"{out}/{mode}_links/study.json"))["models"]:
            rows.append(entry(mode, "links", m["model"], json.load(open(f"{out}/{mode}_links/{m['model']}/sweep.json"))))
    for w in winds:
        if os.path.exists(f"{out}/{mode}_wind_{w}/sweep.json"):
            rows.append(entry(mode, "wind", f"degraded, wind {w} m/s", json.load(open(f"{out}/{mode}_wind_{w}/sweep.json"))))
for t, s in [("paper_arrow", target_seeds), ("paper_sharp_turn", target_seeds), ("v_n20", fleet_seeds), ("grid_n20", fleet_seeds)]:
    if os.path.exists(f"{out}/target_{t}/sweep.json"):
        rows.append(entry("safe", "target", f"{t}, degraded, wind 15 m/s", json.load(open(f"{out}/target_{t}/sweep.json")), s))
json.dump({"disturbance": "wind 10 m/s from 225 deg, moderate turbulence, 2 m position noise", "rows": rows},
          open(f"{out}/links.json", "w"), indent=1)
print(f"{out}/links.json")
PY
