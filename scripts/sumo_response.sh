#!/usr/bin/env bash
# How SUMO's drivers respond to an ego placed by moveToXY (issue 9, item 2): a SUMO
# experiment on motorway3 with no controller (scripts/lib/sumo_response.py), written to
# results/sumo-response/ (response.csv per run, response.md per variant). SEEDS seeds per
# variant (default 10); about a minute.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
out=results/sumo-response
mkdir -p "$out"
.venv/bin/python scripts/lib/sumo_response.py sumo_nets/motorway3/bare.sumocfg "$out/response.csv.tmp" "$out/response.md.tmp" "${SEEDS:-10}"
mv "$out/response.csv.tmp" "$out/response.csv"
mv "$out/response.md.tmp" "$out/response.md"
echo "written: $out/response.md"
