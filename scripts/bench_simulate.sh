#!/usr/bin/env bash
# Wall time of 300 s (simulated) of the default flow (motorway3, 1200 vehicles per hour per
# lane) run by `lanegame simulate` (libsumo in-process, stepped from Rust, reading departures,
# arrivals and collisions every step) and by the bare `sumo -c` of the project environment with
# the same configuration, seed and end time. Prints both and their ratio; each is the fastest
# of RUNS runs (default 3), to keep the other load on the machine out of it.
#
# Usage: scripts/bench_simulate.sh [CONFIG]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=lib/fastest.sh
source "$root/scripts/lib/fastest.sh"
config="${1:-$root/sumo_nets/motorway3/flow_1200.sumocfg}"
runs="${RUNS:-3}"
time_s=300
seed=42

"$root/scripts/setup.sh"
cargo build --release --quiet --manifest-path "$root/Cargo.toml"
lanegame="$root/target/release/lanegame"
sumo="$root/.venv/bin/sumo"
report="$(mktemp)"
trap 'rm -f "$report"' EXIT

echo "bench: $time_s s simulated of $config, seed $seed, fastest of $runs runs"
sumo_s="$(fastest "$report" "$sumo" -c "$config" --end "$time_s" --seed "$seed")"
lanegame_s="$(fastest "$report" "$lanegame" simulate --config "$config" --time "$time_s" --seed "$seed")"
sed 's/^/  lanegame: /' "$report"
awk -v l="$lanegame_s" -v s="$sumo_s" 'BEGIN {
  printf "lanegame simulate: %.3f s\n", l
  printf "sumo -c:           %.3f s\n", s
  printf "ratio:             %.2f (lanegame / sumo)\n", l / s
}'
