#!/usr/bin/env bash
# Regenerate what results/ shows: run the studies of experiments/ (each a sweep file that
# `lanegame sweep` runs as it is, writing its reports into results/) in order, then the
# summaries a study asks for (scripts/lib/summaries.py). Raw records go to
# out/experiments/<study>/ (not committed). Resumable: run it again after an interruption and
# only missing runs are done.
#
#   scripts/experiments.sh                 every study, in the order below
#   scripts/experiments.sh flow-density    the named studies only
#
# JOBS sets the runs at once (default: the number of cores); LANEGAME a frozen binary to use
# instead of building. The full set is many hours on 2 cores: the classifier alone is about
# 12 000 runs. The studies that are not sweeps have scripts of their own: scripts/sumo_signals.sh,
# scripts/sumo_response.sh, scripts/bench_cost.sh.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
[ -n "${LANEGAME:-}" ] || cargo build --release --quiet
L="${LANEGAME:-target/release/lanegame}"
all=(paper-figures paper-mc mismatch-kinematic flow-density motorway-ablation motorway-nets motorway-ramp onramp-braking onramp-guard flow-braking foreign-net classifier flow-belief flow-defaults onramp-gap-seeking onramp-horizon merge-steering-dev merge-steering merge-added-lanes-dev merge-turn-back-dev merge-defaults hard-traffic payoff-boxes merge-classifier merge-follower-guard-dev merge-follower-guard merge-lane-end-dev merge-lane-end)
studies=("$@")
[ ${#studies[@]} -gt 0 ] || studies=("${all[@]}")
jobs=()
[ -z "${JOBS:-}" ] || jobs=(--jobs "$JOBS")
for study in "${studies[@]}"; do
  file="experiments/$study.toml"
  [ -f "$file" ] || { echo "experiments: no study $file (studies: ${all[*]})" >&2; exit 2; }
  echo "experiments: $study"
  "$L" sweep "$file" --out "out/experiments/$study" "${jobs[@]}"
  if grep -q '^\[summary' "$file"; then
    .venv/bin/python scripts/lib/summaries.py "$file" "out/experiments/$study"
  fi
done
echo "experiments: done (raw records in out/experiments/)"
