#!/usr/bin/env python3
"""The AUC of the final P0 over one set of runs' drivers, resampled to the distribution of time
in range of another's (the strata of classifier.py: under 10 s, 10-30 s, longer): how much of
the gap between two scenarios' AUCs the time their drivers were in range accounts for.

usage: auc_reweighted.py RUNS_DIR TARGET_RUNS_DIR

Prints the AUC of RUNS_DIR's scored drivers as they are, and the median and 95 % range of the
AUC over 1000 resamples (fixed seed) drawn, stratum by stratum, in TARGET_RUNS_DIR's shares.
Standard library only.
"""
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from classifier import IN_RANGE_S, load, rank_auc  # noqa: E402

ROUNDS = 1000


def stratum(history):
    seen = history["last_seen_s"] - history["first_seen_s"]
    return next(k for k, (lo, hi) in enumerate(IN_RANGE_S) if lo <= seen < (hi or float("inf")))


def scored(folder):
    return [(h["final_p0"], h["kind"] == "aggressive", stratum(h)) for h in load(folder) if h["updates"] > 0]


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__.strip().splitlines()[4])
    drivers, target = scored(sys.argv[1]), scored(sys.argv[2])
    for folder, found in ((sys.argv[1], drivers), (sys.argv[2], target)):
        if not found:
            sys.exit(f"auc_reweighted.py: {folder}: no completed run records with scored drivers")
    shares = [sum(1 for d in target if d[2] == k) / len(target) for k in range(len(IN_RANGE_S))]
    strata = [[d[:2] for d in drivers if d[2] == k] for k in range(len(IN_RANGE_S))]
    if any(share and not group for share, group in zip(shares, strata)):
        sys.exit("auc_reweighted.py: a stratum of the target has no drivers to resample")
    rng = random.Random(0)
    values = sorted(
        rank_auc([rng.choice(group) for group, share in zip(strata, shares) for _ in range(round(share * len(drivers)))])
        for _ in range(ROUNDS))
    print(f"{sys.argv[1]}: AUC {rank_auc([d[:2] for d in drivers]):.3f} over {len(drivers)} drivers; "
          f"resampled to the time in range of {sys.argv[2]} ({', '.join(f'{s:.0%}' for s in shares)}): "
          f"{values[ROUNDS // 2]:.3f} [{values[int(0.025 * ROUNDS)]:.3f}, {values[int(0.975 * ROUNDS)]:.3f}]")


if __name__ == "__main__":
    main()
