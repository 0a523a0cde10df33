#!/usr/bin/env python3
"""How the smaller boxes cost the merges (results/payoff-boxes): the seeds of that study where
adaptive with its boxes held at the prior's merged and with its boxes capped at the prior's (so
that they shrink below it for drivers held cautious) did not, run again with traces, both
variants; beside them, as a control, the first five seeds per share where both merged. For
each, when the held ego starts across into lane 0: how far along the road the capped ego is
then against it and at what speed, and where the capped ego ends.

Usage: scripts/payoff_boxes_trace.py [RECORDS]   (default out/experiments/payoff-boxes, which
`scripts/experiments.sh payoff-boxes` fills)
"""

import json
import statistics
import sys
import tempfile
from pathlib import Path

from payoff_trace import ROOT, ego_at, rows, run_traced, starts_across

sys.path.insert(0, str(ROOT / "scripts/lib"))
from payoff import load  # noqa: E402  (the records as scripts/lib/payoff.py reads them)

SHARES = ("0.2", "0.5", "0.8")
VARIANTS = (("capped", ["--set", "core.disturbance.driver_p0_max=0.5"]),
            ("held", ["--set", "core.disturbance.driver_p0_min=0.5", "--set", "core.disturbance.driver_p0_max=0.5"]))
CONTROLS = 5


def merged(folder):
    """Seed -> whether adaptive changed lane, from one sweep's records."""
    runs = load(str(folder / "runs"), "adaptive")
    if not runs:
        sys.exit(f"payoff_boxes_trace: no records in {folder}/runs: run scripts/experiments.sh payoff-boxes first")
    return {seed: run["lc"] is not None for seed, run in runs.items()}


def main():
    records = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "out/experiments/payoff-boxes"
    cases = []
    for share in SHARES:
        capped, held = merged(records / f"share-{share}-capped"), merged(records / f"share-{share}-held")
        seeds = sorted(set(capped) & set(held))
        cases += [("only held merged", share, s) for s in seeds if held[s] and not capped[s]]
        cases += [("both merged", share, s) for s in [s for s in seeds if held[s] and capped[s]][:CONTROLS]]
    work = Path(tempfile.mkdtemp(prefix="payoff-boxes."))
    print("| seeds | share | seed | held starts across | held ego then: x, speed | capped ego then: x ahead, speed "
          "| capped ego at the end |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    ahead = {"only held merged": [], "both merged": []}
    for group, share, seed in cases:
        run_dir = work / share
        run_dir.mkdir(exist_ok=True)
        run_traced(run_dir, VARIANTS, seed, share)
        held, capped = rows(run_dir / f"held-{seed}.trace.jsonl"), rows(run_dir / f"capped-{seed}.trace.jsonl")
        t0 = starts_across(held)
        h, c = ego_at(held, t0), ego_at(capped, t0)
        end = json.load(open(run_dir / f"capped-{seed}.json"))["outcome"]["end"]
        ahead[group].append(c["x"] - h["x"])
        print(f"| {group} | {share} | {seed} | {t0:.1f} s | {h['x']:.0f} m, {h['v']:.1f} m/s | {c['x'] - h['x']:+.0f} m, "
              f"{c['v']:.1f} m/s | {capped[-1]['ego']['x']:.0f} m, {capped[-1]['ego']['v']:.1f} m/s, {end} |")
    print()
    for group, xs in ahead.items():
        if xs:
            print(f"{group}: {len(xs)} seeds, the capped ego ahead by more than 1 m in {sum(x > 1 for x in xs)}, "
                  f"behind by more than 1 m in {sum(x < -1 for x in xs)}, median {statistics.median(xs):+.0f} m")


if __name__ == "__main__":
    main()
