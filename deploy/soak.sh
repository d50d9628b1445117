#!/usr/bin/env bash
# Soak: paper_arrow flown in realtime xX for M minutes of mission time by five agents started by
# hand, agents SIGKILLed and restarted at random (seeded), the RSS of every process sampled.
# Usage: deploy/soak.sh [--minutes M (30)] [--quick (3 minutes, one kill)] [--seed S (1)]
#                       [--time-scale X (20)] [--kill-every-s S (12)] [--out DIR] [--domain D (65)]
#                       [--bin DIR (build/bin: skein-ground, skein-agent)]
# Verdict (exit 0 only if all hold): the run completes, 0 collisions, every kill recovered (an
# outage with rejoined_at_step per kill), and, for runs of 10 minutes or more, the RSS of the
# ground station and of every agent that lived 30 s or more grew at most --rss-growth-mb (5)
# from its sample at a third of its life to its last one. Writes DIR/rss.csv (t_s,role,pid,rss_kb),
# DIR/kills.csv (t_s,uav,pid), DIR/verdict.txt, and the run's folder DIR/run.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
minutes=30
seed=1
scale=20
kill_every=12
out="$here/results/soak"
domain=65
rss_growth_mb=5
quick=0
bin="${BUILD_DIR:-$here/build}/bin"
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) minutes="$2"; shift 2 ;;
    --quick) quick=1; minutes=3; shift ;;
    --seed) seed="$2"; shift 2 ;;
    --time-scale) scale="$2"; shift 2 ;;
    --kill-every-s) kill_every="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --rss-growth-mb) rss_growth_mb="$2"; shift 2 ;;
    --bin) bin="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "soak: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
[ -x "$bin/skein-ground" ] && [ -x "$bin/skein-agent" ] || { echo "soak: build first ($bin)" >&2; exit 2; }
rm -rf "$out" && mkdir -p "$out"
run_id=$((4400 + seed))
duration_s=$((minutes * 60))
sed "s/^duration_s: .*/duration_s: $duration_s/" "$here/deploy/scenarios/paper_arrow.yaml" >"$out/scenario.yaml"
RANDOM=$seed

declare -A pid_of
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT
start_agent() {  # UAV id
  "$bin/skein-agent" --id "$1" --domain "$domain" --run-id "$run_id" --quiet >>"$out/agent$1.log" 2>&1 &
  pid_of[$1]=$!
  pids+=($!)
}
for id in 1 2 3 4 5; do start_agent "$id"; done
"$bin/skein-ground" --scenario "$out/scenario.yaml" --out "$out/run" --domain "$domain" --run-id "$run_id" \
  --clock realtime --time-scale "$scale" --rejoin-timeout-s 30 --no-plots --quiet >"$out/ground.log" 2>&1 &
ground=$!
pids+=($ground)

t0=$(date +%s.%N)
now() { awk -v a="$(date +%s.%N)" -v b="$t0" 'BEGIN { printf "%.1f", a - b }'; }
rss() { awk '/^VmRSS:/ { print $2 }' "/proc/$1/status" 2>/dev/null || true; }
echo "t_s,role,pid,rss_kb" >"$out/rss.csv"
echo "t_s,uav,pid" >"$out/kills.csv"
# Kills from 15 s of wall time on, and not in the last 25 s (each rejoin needs a few seconds).
wall_s=$(awk -v d="$duration_s" -v x="$scale" 'BEGIN { printf "%d", d / x }')
first_kill=15
last_kill=$((wall_s - 25))
next_kill=$((first_kill + RANDOM % kill_every))
[ "$quick" = 1 ] && { first_kill=5; last_kill=7; next_kill=5; }
kills=0
while kill -0 "$ground" 2>/dev/null; do
  t=$(now)
  r=$(rss "$ground"); [ -n "$r" ] && echo "$t,ground,$ground,$r" >>"$out/rss.csv"
  for id in 1 2 3 4 5; do
    r=$(rss "${pid_of[$id]}"); [ -n "$r" ] && echo "$t,uav$id,${pid_of[$id]},$r" >>"$out/rss.csv"
  done
  ti=${t%.*}
  if [ "$ti" -ge "$next_kill" ] && [ "$ti" -le "$last_kill" ]; then
    victim=$((1 + RANDOM % 5))
    kill -9 "${pid_of[$victim]}" 2>/dev/null || true
    echo "$t,$victim,${pid_of[$victim]}" >>"$out/kills.csv"
    kills=$((kills + 1))
    start_agent "$victim"  # the same command line, at once
    next_kill=$((ti + kill_every / 2 + RANDOM % kill_every))
    [ "$quick" = 1 ] && next_kill=$((last_kill + 1))
  fi
  sleep 1
done
set +e
wait "$ground"
ground_rc=$?
set -e

summary="$out/run/summary.json"
status="$out/run/run_status.json"
collisions=$(grep -o '"collisions": *[0-9]*' "$summary" 2>/dev/null | head -1 | grep -o '[0-9]*$' || true)
collisions=${collisions:-?}
outages=$(grep -c '"lost_at_step"' "$status" 2>/dev/null || true)
recovered=$(grep -E -c '"rejoined_at_step": [0-9]+' "$status" 2>/dev/null || true)
outages=${outages:-0}
recovered=${recovered:-0}
# RSS growth per process, from the sample at a third of its life to its last (kB -> MB).
rss_table=$(awk -F, 'NR > 1 { key = $2 " " $3; n[key]++; t[key, n[key]] = $1; v[key, n[key]] = $4 }
  END { for (k in n) { life = t[k, n[k]] - t[k, 1]; i = int(n[k] / 3) + 1;
          printf "%s %.0f %.1f %.1f %.1f\n", k, life, v[k, i] / 1024, v[k, n[k]] / 1024, (v[k, n[k]] - v[k, i]) / 1024 } }' \
  "$out/rss.csv" | sort)
worst=$(echo "$rss_table" | awk '$3 >= 30 && $6 > w { w = $6 } END { printf "%.1f", w + 0 }')
{
  echo "soak: paper_arrow, realtime x$scale, $minutes min of mission time, seed $seed"
  echo "ground exit code: $ground_rc"
  echo "kills: $kills, outages: $outages, recovered: $recovered"
  echo "collisions: $collisions"
  echo "RSS per process (role pid life_s rss_at_third_mb rss_last_mb growth_mb):"
  echo "$rss_table"
  echo "largest RSS growth of a process that lived 30 s or more: $worst MB"
} | tee "$out/verdict.txt"
ok=1
[ "$ground_rc" = 0 ] || ok=0
[ "$collisions" = 0 ] || ok=0
[ "$outages" -ge "$kills" ] && [ "$recovered" = "$outages" ] || ok=0
if [ "$minutes" -ge 10 ]; then
  awk -v w="$worst" -v m="$rss_growth_mb" 'BEGIN { exit !(w <= m) }' || ok=0
else
  echo "RSS not judged: shorter than 10 minutes of mission time" | tee -a "$out/verdict.txt"
fi
if [ "$ok" = 1 ]; then echo "soak: PASS" | tee -a "$out/verdict.txt"; exit 0; fi
echo "soak: FAIL" | tee -a "$out/verdict.txt"
exit 1
