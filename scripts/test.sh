#!/usr/bin/env bash
# The project's test command: set up what is missing (pinned SUMO in .venv), then run
# every test (unit, property and integration tests against real libsumo) in release mode.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
cargo test --release "$@"
