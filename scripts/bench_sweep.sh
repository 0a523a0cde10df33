#!/usr/bin/env bash
# Sweep throughput: the same grid of default `flow` runs (motorway3, 1200 veh/h/lane,
# adaptive and robust, SEEDS seeds each) swept with --jobs 1 and with --jobs 2 into
# fresh folders; prints both wall times, runs per minute, and the speed-up (target on
# a 2-core machine: at least 1.7).
#
# Usage: SEEDS=6 scripts/bench_sweep.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seeds="${SEEDS:-6}"
"$root/scripts/setup.sh"
cargo build --release --quiet --manifest-path "$root/Cargo.toml"
lanegame="$root/target/release/lanegame"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
runs=$((2 * seeds))

sweep_s() {
  local start end
  start="$(date +%s.%N)"
  "$lanegame" sweep --scenario "$root/sumo_nets/scenarios/flow.toml" --strategies adaptive,robust \
    --seeds "$seeds" --jobs "$1" --out "$work/jobs$1" 2>/dev/null
  end="$(date +%s.%N)"
  awk -v a="$start" -v b="$end" 'BEGIN { printf "%.2f", b - a }'
}

echo "bench: $runs default flow runs (adaptive and robust, $seeds seeds), jobs 1 then jobs 2"
one="$(sweep_s 1)"
two="$(sweep_s 2)"
awk -v one="$one" -v two="$two" -v n="$runs" 'BEGIN {
  printf "--jobs 1: %6.2f s  (%.1f runs per minute)\n", one, 60 * n / one
  printf "--jobs 2: %6.2f s  (%.1f runs per minute)\n", two, 60 * n / two
  printf "speed-up: %.2f (jobs 1 / jobs 2)\n", one / two
}'
