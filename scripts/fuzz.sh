#!/usr/bin/env bash
# Fuzz the scenario and sweep loaders for SECONDS (default 600) on the stable toolchain:
# hostile variants of the bundled scenarios and sweep files, accepted paper scenarios run on
# the kinematic backend (see src/fuzz.rs). Inputs that break a property or panic are saved
# in target/fuzz-crashes/; the exit code is 1 when there was any.
#   scripts/fuzz.sh [SECONDS] [SEED]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
exec nice -n 5 cargo run --release --quiet --example fuzz -- "${1:-600}" "${2:-1}"
