#!/usr/bin/env bash
# Regenerate everything results/ shows: the documented full run. The raw run records go
# to out/results/ (not committed); the reports (tables, CSV, summary.json, plots) to
# results/. About two hours on 2 cores with the default seed counts (FLOW_SEEDS=200,
# SIDE_SEEDS=30, ABLATION_SEEDS=60, NET_SEEDS=200, RAMP_SEEDS=60). Every step is resumable: run it again after an
# interruption and only missing runs are done. FLOWS_ONLY=1 skips the paper's scenarios
# (steps 1-3), which the motorway mode does not touch.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
[ -n "${LANEGAME:-}" ] || cargo build --release --quiet
L="${LANEGAME:-target/release/lanegame}"  # LANEGAME: a frozen copy while you keep building
S=sumo_nets/scenarios
raw=out/results

report() { # report <raw folder> <results folder> [report options]
  local from="$1" to="$2"
  shift 2
  rm -rf "$to"
  "$L" report "$from/runs" --out "$to" "$@" > /dev/null
}

if [ -z "${FLOWS_ONLY:-}" ]; then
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
fi

# 4. The motorway (flow.toml, in the motorway mode: README "The motorway mode") at four
#    densities: adaptive and SUMO's own lane-change model on FLOW_SEEDS seeds each,
#    nominal and robust on SIDE_SEEDS; with the collision taxonomy and the classifier.
FLOW_SEEDS="${FLOW_SEEDS:-200}"
SIDE_SEEDS="${SIDE_SEEDS:-30}"
ABLATION_SEEDS="${ABLATION_SEEDS:-60}"
densities=flow.density_veh_h_lane=400,800,1200,1600
"$L" sweep --scenario "$S/flow.toml" --strategies adaptive,sumo --seeds "$FLOW_SEEDS" \
  --grid "$densities" --trace-seeds 0 --out "$raw/flow-density"
"$L" sweep --scenario "$S/flow.toml" --strategies nominal,robust --seeds "$SIDE_SEEDS" \
  --grid "$densities" --out "$raw/flow-density-side"
rm -rf results/flow-density
"$L" report "$raw/flow-density/runs" "$raw/flow-density-side/runs" --out results/flow-density > /dev/null

# 5. Ablation of the motorway mode at 1600 veh/h/lane, adaptive, ABLATION_SEEDS seeds:
#    all on, each switch off, all off (the paper's form in flows), and all on with N = 3.
ablation() { # ablation <name> [FIELD=VALUE ...]
  local name="$1"
  shift
  local grid=(--grid flow.density_veh_h_lane=1600)
  for kv in "$@"; do grid+=(--grid "$kv"); done
  "$L" sweep --scenario "$S/flow.toml" --strategies adaptive --seeds "$ABLATION_SEEDS" "${grid[@]}" \
    --out "$raw/ablation/$name"
}
ablation all-on
ablation ahead-off core.safety.safe_distance_ahead=false
ablation cut-in-off core.safety.cut_in=false
ablation cut-in-grading-off core.safety.cut_in_grading_m=0
ablation cut-in-weight-1 core.safety.cut_in_weight=1
ablation cut-in-hard-off core.safety.cut_in_hard_brake_mps2=0
ablation gap-seeking-on core.safety.gap_seeking=true
ablation lateral-reaction-off core.safety.lateral_reaction=false
ablation insertion-off flow.safe_insertion=false
ablation all-off core.safety.safe_distance_ahead=false core.safety.cut_in=false \
  core.safety.lateral_reaction=false flow.safe_insertion=false
ablation horizon-3 core.timing.horizon=3
rm -rf results/motorway/ablation
"$L" report "$raw/ablation" --out results/motorway/ablation > /dev/null

# 6. The curved net (flow-curved.toml) and a 160 km/h limit (flow-160.toml), adaptive and
#    SUMO's model at 1200 veh/h/lane, NET_SEEDS seeds each.
NET_SEEDS="${NET_SEEDS:-200}"
for net in curved 160; do
  "$L" sweep --scenario "$S/flow-$net.toml" --strategies adaptive,sumo --seeds "$NET_SEEDS" \
    --grid flow.density_veh_h_lane=1200 --out "$raw/flow-$net"
  report "$raw/flow-$net" "results/motorway/$net"
done

# 7. The on-ramp net (flow-ramp.toml, net ramp3: an acceleration lane joining and dropping
#    across the ego's lane change): every strategy at the flow's default density.
"$L" sweep --scenario "$S/flow-ramp.toml" --strategies nominal,adaptive,robust,sumo --seeds "$SIDE_SEEDS" \
  --out "$raw/flow-ramp"
report "$raw/flow-ramp" results/motorway/ramp

# 7b. The ego merging from ramp3's on-ramp (flow-onramp.toml): every strategy on RAMP_SEEDS
#     seeds, and adaptive without the stop at the lane's end (core.safety.lane_ends = false).
RAMP_SEEDS="${RAMP_SEEDS:-60}"
"$L" sweep --scenario "$S/flow-onramp.toml" --strategies nominal,adaptive,robust,sumo --seeds "$RAMP_SEEDS" \
  --out "$raw/flow-onramp"
report "$raw/flow-onramp" results/motorway/onramp
"$L" sweep --scenario "$S/flow-onramp.toml" --strategies adaptive --seeds "$RAMP_SEEDS" \
  --grid core.safety.lane_ends=false --out "$raw/flow-onramp-lane-ends-off"
report "$raw/flow-onramp-lane-ends-off" results/motorway/onramp-lane-ends-off

# 8. A network the project did not make: SUMO's own "ramp" game scenario with its own demand
#    (scripts/lib/sumo-game-ramp.toml, its paths made this checkout's), every strategy.
game="$(ls -d "$root"/.venv/lib/python3*/site-packages/sumo/tools/game | head -1)"
mkdir -p "$raw"
sed -e "s|/path/to/lanegame/.venv/lib/python3.11/site-packages/sumo/tools/game|$game|" \
  -e "s|/path/to/lanegame|$root|" scripts/lib/sumo-game-ramp.toml > "$raw/sumo-game-ramp.toml"
"$L" compare --scenario "$raw/sumo-game-ramp.toml" --seeds "$SIDE_SEEDS" --out "$raw/foreign-net" > /dev/null
report "$raw/foreign-net" results/foreign-net

echo "results: regenerated under results/ (raw records in $raw/)"
