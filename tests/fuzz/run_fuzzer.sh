#!/usr/bin/env bash
# One bounded fuzzing run (ctest's Fuzz.* tests): FUZZER over RUNS inputs, starting from the
# seed folders, from a fixed seed. New inputs go to a scratch folder (never into the committed
# corpus); a crash, a hang (10 s) or a broken property leaves its input in ARTIFACTS.
# Usage: run_fuzzer.sh FUZZER RUNS ARTIFACTS [-FLAG=VALUE...] SEED_DIR...
set -euo pipefail
fuzzer=$1 runs=$2 artifacts=$3
shift 3
if [ ! -x "$fuzzer" ]; then
  why="$fuzzer is not built: deploy/setup.sh --with-fuzzers (test.sh) builds them in the clang build dir BUILD_DIR-fuzz"
  if [ "${CI:-}" = true ]; then
    echo "FAILED: $why" >&2
    exit 1
  fi
  echo "SKIPPED: $why"
  exit 77
fi
flags=() seeds=()
for a in "$@"; do
  case "$a" in
    -*) flags+=("$a") ;;
    *) [ -d "$a" ] && seeds+=("$a") ;;
  esac
done
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
mkdir -p "$artifacts"
rc=0
"$fuzzer" -runs="$runs" -seed=1 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$artifacts/" "${flags[@]}" "$scratch" "${seeds[@]}" || rc=$?
exit "$rc"
