#!/usr/bin/env bash
# Regenerate everything results/ shows: the documented full run. The raw run records go
# to out/results/ (not committed); the reports (tables, CSV, summary.json, plots) to
# results/. About 15 minutes on 2 cores. Every step is resumable: run it again after an
# interruption and only missing runs are done.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
cargo build --release --quiet
L=target/release/lanegame
S=sumo_nets/scenarios
raw=out/results

report() { # report <raw folder> <results folder> [report options]
  local from="$1" to="$2"
  shift 2
  rm -rf "$to"
  "$L" report "$from/runs" --out "$to" "$@" > /dev/null
}

# 1. The paper's scenario as in its figures 4 and 5: deterministic (no mismatch), one
#    run per strategy with traces, in the kinematic backend and in SUMO.
for b in kinematic sumo; do
  "$L" sweep --scenario "$S/paper.toml" --backend "$b" --strategies nominal,adaptive,robust \
    --seeds 1 --trace-seeds 0 --out "$raw/paper-figures-$b"
  report "$raw/paper-figures-$b" "results/paper-figures/$b"
done

# 2. The paper's Monte Carlo (table I): 100 seeds per strategy, humans off their model by
#    W_m draws; kinematic backend (three planner strategies) and SUMO (plus SUMO's own
#    lane-change model).
"$L" compare --backend kinematic --out "$raw/paper-mc-kinematic" > /dev/null
report "$raw/paper-mc-kinematic" results/paper-mc/kinematic
# The kinematic backend stepped at SUMO's 0.1 s instead of the paper's 0.5 s.
"$L" compare --backend kinematic --set kinematic_step_s=0.1 --out "$raw/paper-mc-kinematic-0.1s" > /dev/null
report "$raw/paper-mc-kinematic-0.1s" results/paper-mc/kinematic-0.1s
"$L" compare --backend sumo --out "$raw/paper-mc-sumo" > /dev/null
report "$raw/paper-mc-sumo" results/paper-mc/sumo

# 3. How much model mismatch the strategies stand (kinematic backend, 100 seeds each).
"$L" sweep --scenario "$S/paper-mc.toml" --backend kinematic --strategies nominal,adaptive,robust \
  --seeds 100 --grid mismatch_scale=0,1,2,4,8 --out "$raw/mismatch-kinematic"
report "$raw/mismatch-kinematic" results/mismatch-kinematic

# 4. Density sweep on the realistic motorway with all four strategies, and the classifier
#    of SUMO drivers (aggressive against cautious vehicle types).
"$L" sweep --scenario "$S/flow.toml" --strategies nominal,adaptive,robust,sumo --seeds 20 \
  --grid flow.density_veh_h_lane=400,800,1200,1600 --trace-seeds 0 --out "$raw/flow-density"
report "$raw/flow-density" results/flow-density

echo "results: regenerated under results/ (raw records in $raw/)"
