#!/usr/bin/env bash
# Cost growth of one ego decision (issue 8): the criterion group `decision` of
# benches/core.rs (the paper's form at N = 2, 3 with 3, 8, 16 neighbours; the motorway
# mode at N = 2, 3, 4 with 3, 8, 16, 32 neighbours), then a table and a plot of the
# medians into results/cost-growth/ (table.md, cost.svg). Run it on an otherwise idle
# machine: criterion measures wall time.
#
# Usage: scripts/bench_cost.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
cargo bench --bench core --quiet -- decision/ > /dev/null
python3 scripts/lib/plot_cost.py target/criterion/decision results/cost-growth
