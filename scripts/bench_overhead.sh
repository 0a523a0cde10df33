#!/usr/bin/env bash
# Controller overhead in SUMO: a 300 s (simulated) `flow` run at 1200 vehicles per hour
# per lane on motorway3 with the adaptive ego, against the same SUMO configuration and
# traffic (same route file, same seed) stepped with no controller, in one invocation.
# The ego is in for the last ~110 s (the motorway is 4 km long); besides the whole-run
# ratio, the script prints the ratio over that phase alone (the first 190 s, identical in
# both, timed separately and taken off). Each time is the fastest of RUNS runs (default 3).
# The run record of the controlled run holds the decision latency (median, p99).
#
# Usage: scripts/bench_overhead.sh [DENSITY]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=lib/fastest.sh
source "$root/scripts/lib/fastest.sh"
density="${1:-1200}"
runs="${RUNS:-3}"
seed=7
warmup=190
"$root/scripts/setup.sh"
cargo build --release --quiet --manifest-path "$root/Cargo.toml"
lanegame="$root/target/release/lanegame"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
sets=(--set "flow.density_veh_h_lane=$density" --set "flow.warmup_s=$warmup" --set flow.insert_x_m=300
      --set flow.section_m=3600 --set duration_s=110 --set flow.insert_timeout_s=0.1)
config="$root/sumo_nets/motorway3/bare.sumocfg"

"$lanegame" routes --scenario "$root/sumo_nets/scenarios/flow.toml" "${sets[@]}" --out "$work/flow.rou.xml" >/dev/null


bare() {
  "$lanegame" simulate --config "$config" --sumo-arg=--route-files --sumo-arg="$work/flow.rou.xml" --seed "$seed" --time "$1"
}

echo "bench: flow at $density veh/h/lane on motorway3, seed $seed, fastest of $runs runs"
controlled_s="$(fastest "$work/last.txt" "$lanegame" run --scenario "$root/sumo_nets/scenarios/flow.toml" "${sets[@]}" \
  --strategy adaptive --seed "$seed" --record "$work/record.json")"
end_s="$(python3 -c "import json; r = json.load(open('$work/record.json')); print(r['outcome']['end_time_s'] if r['outcome'] else $warmup)")"
bare_s="$(fastest "$work/last.txt" bare "$end_s")"
warm_s="$(fastest "$work/last.txt" bare "$warmup")"
python3 - "$work/record.json" "$controlled_s" "$bare_s" "$warm_s" "$end_s" <<'PY'
import json, sys
record, controlled, bare, warm, end = sys.argv[1], *map(float, sys.argv[2:])
r = json.load(open(record))
lat = r["timing"]["latency"]
print(f"controlled run (adaptive ego): {controlled:.3f} s wall for {end:.1f} s simulated ({r['status']}, ended {r['outcome']['end'] if r['outcome'] else '-'})")
print(f"bare SUMO, same traffic:       {bare:.3f} s wall")
print(f"ratio:                         {controlled / bare:.2f} (controlled / bare)")
print(f"  of which the warm-up (no ego yet): {warm:.3f} s bare")
phase = (controlled - warm) / max(bare - warm, 1e-9)
print(f"ratio with the ego in:         {phase:.2f} ({controlled - warm:.3f} s against {bare - warm:.3f} s)")
print(f"decision latency:              median {lat['median_ms']:.3f} ms, p99 {lat['p99_ms']:.3f} ms over {lat['decisions']} decisions")
PY
