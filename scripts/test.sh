#!/usr/bin/env bash
# The project's test command: set up what is missing (pinned SUMO and the Python package in
# .venv), then run every test (unit, property and integration tests against real libsumo) in
# release mode, then the Python package's tests (pytest, tests/python) against the same SUMO.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
scripts/setup.sh
cargo test --release "$@"
.venv/bin/python -m pytest -q tests/python
