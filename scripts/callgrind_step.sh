#!/usr/bin/env bash
# Instructions per control step of the paper scenario (examples/control_step.rs, the
# scene of `control_step/paper_N2`), counted by valgrind's callgrind: repeatable where
# wall times are noisy, for before/after comparisons of the decision core. Counts N steps
# and 0 steps (the set-up alone) and prints the difference over N.
#
#   scripts/callgrind_step.sh [N]        (default 200; needs valgrind: apt-get install valgrind)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
n="${1:-200}"
command -v valgrind >/dev/null || { echo "callgrind_step: valgrind not found (Debian: apt-get install valgrind)" >&2; exit 1; }
cargo build --release --quiet --example control_step
bin=target/release/examples/control_step
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
count() { valgrind --tool=callgrind --callgrind-out-file="$tmp/out" "$bin" "$1" 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p'; }
steps="$(count "$n")"
setup="$(count 0)"
echo "control step, paper scenario, N = 2: $(( (steps - setup) / n )) instructions per step ($n steps, $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- src || echo ', with uncommitted changes'))"
