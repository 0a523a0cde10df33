#!/usr/bin/env bash
# The project's main job: set up what is missing, build, and compare the nominal,
# adaptive, robust and SUMO strategies on the bundled default scenario (the paper's
# four-vehicle lane change in SUMO). Extra arguments go to `lanegame compare`.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
cargo build --release --quiet
exec target/release/lanegame compare "$@"
