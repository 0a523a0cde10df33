#!/usr/bin/env bash
# Do SUMO's drivers signal before they move across the road? The evidence for
# core.disturbance.driver_lateral = "signalled" (docs/choices.md): a SUMO experiment on the
# bundled motorway3 flows with no controller (scripts/lib/sumo_signals.py), written to
# results/sumo-signals/signals.md. SEEDS seeds of 300 s per density (default 3); a few minutes.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
out=results/sumo-signals
mkdir -p "$out"
.venv/bin/python scripts/lib/sumo_signals.py "$out/signals.md.tmp" --seeds "${SEEDS:-3}" \
  800:sumo_nets/motorway3/flow_800.sumocfg 1200:sumo_nets/motorway3/flow_1200.sumocfg 1800:sumo_nets/motorway3/flow_1800.sumocfg
mv "$out/signals.md.tmp" "$out/signals.md"
echo "written: $out/signals.md"
