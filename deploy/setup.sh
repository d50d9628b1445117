#!/usr/bin/env bash
# Installs the Debian packages Skein needs (if missing), then configures and builds it in build/
# (gcc) and, with --with-fuzzers (test.sh), its libFuzzer targets in build-fuzz/ (clang; only
# the fuzzers, tests/fuzz). Usage: deploy/setup.sh [--no-build | --with-fuzzers]
# Environment: BUILD_DIR (default build), JOBS.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

packages=(build-essential cmake ninja-build pkg-config
          libeigen3-dev libnlopt-cxx-dev libnlopt-dev libyaml-cpp-dev libspdlog-dev libgtest-dev
          nlohmann-json3-dev libcli11-dev
          libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
          gnuplot-nox procps coinor-libipopt-dev libpng-dev openssl
          iproute2 tcpdump  # the test bed of hosts (deploy/hosts.sh) and its packet captures
          python3 universal-ctags git  # tools/check_layers.py, docs_tables.py (HouseRules.*, DocsTables.*)
          libxml2-utils  # xmllint: every shipped XML profile is well formed (HouseRules.ShippedXmlIsWellFormed)
          clang libclang-rt-14-dev)  # libFuzzer and the sanitizers of Debian 12's clang 14
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

[ "${1:-}" = "--no-build" ] && exit 0
build_dir="${BUILD_DIR:-build}"
jobs="${JOBS:-$(nproc)}"
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j "$jobs"
[ "${1:-}" = "--with-fuzzers" ] || exit 0
# The fuzzers, in a build of their own: ctest's Fuzz.* tests in build/ run them from there.
CC=clang CXX=clang++ cmake -S . -B "$build_dir-fuzz" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSKEIN_FUZZ=ON >/dev/null
cmake --build "$build_dir-fuzz" -j "$jobs" --target skein_fuzzers
