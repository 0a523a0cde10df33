#!/usr/bin/env python3
"""Adaptive against robust on the same seeds, from lanegame run records (issue 9, "the belief
pays off"), standard library only.

usage: payoff.py OUT_MD FIRST_DIR[,DIR...][@STRATEGY]|SECOND_DIR[,DIR...][@STRATEGY]:LABEL ...

Each spec pairs the records of one strategy in the first folders (adaptive unless named)
with those of one strategy in the second (robust unless named; a folder may hold both) by
seed. Per spec: each side's lane-change
rate with a 95 % Wilson interval; the seeds where only one changed lane, with a two-sided
sign test; where both did, how often the first changed lane sooner (a shorter lane-change
distance from the insertion, by more than 1 m) or later, with a sign test, and the median
distances; collisions; and from traced runs, the runs in which the ego went more than 1 m
to the right of its start lane's centre (away from the target lane) and how many of those
changed lane. Writes a Markdown file and prints it.
"""
import glob
import json
import math
import os
import sys

# A lane change sooner or later by less than this is a tie (m).
TIE_M = 1.0
# A move to the right of the start lane's centre larger than this is a move away (m).
AWAY_M = 1.0


def wilson(k, n, z=1.96):
    p = k / n
    den = 1 + z * z / n
    c = (p + z * z / (2 * n)) / den
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return f"{100 * p:.1f} % [{100 * (c - h):.1f}, {100 * (c + h):.1f}]"


def sign_test(a, b):
    """Two-sided exact sign test of a against b discordant pairs."""
    n, k = a + b, min(a, b)
    return 1.0 if n == 0 else min(1.0, 2 * sum(math.comb(n, i) for i in range(k + 1)) / 2 ** n)


def went_away(trace_path, start_y):
    try:
        with open(trace_path) as f:
            return any(json.loads(line)["ego"]["y"] < start_y - AWAY_M for line in f)
    except FileNotFoundError:
        return None


def load(folders, strategy):
    runs = {}
    for folder in folders.split(","):
        for path in sorted(glob.glob(os.path.join(folder, "*.json"))):
            rec = json.load(open(path))
            if rec.get("strategy") != strategy or not rec.get("outcome"):
                continue
            o = rec["outcome"]
            lc = o.get("lane_change")
            start_y = None
            trace = path[: -len(".json")] + ".trace.jsonl"
            if os.path.exists(trace):
                with open(trace) as f:
                    start_y = json.loads(f.readline())["ego"]["y"]
            runs[rec["seed"]] = {
                "lc": lc["distance_m"] if lc else None,
                "collided": bool(o.get("collided")),
                "away": went_away(trace, start_y) if start_y is not None else None,
            }
    return runs


def median(xs):
    xs = sorted(xs)
    n = len(xs)
    return float("nan") if n == 0 else (xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2]))


def row(label, a, r):
    seeds = sorted(set(a) & set(r))
    n = len(seeds)
    if n == 0:
        return f"| {label} | 0 | | | | | | | |"
    lc_a = sum(a[s]["lc"] is not None for s in seeds)
    lc_r = sum(r[s]["lc"] is not None for s in seeds)
    only_a = sum(a[s]["lc"] is not None and r[s]["lc"] is None for s in seeds)
    only_r = sum(r[s]["lc"] is not None and a[s]["lc"] is None for s in seeds)
    both = [s for s in seeds if a[s]["lc"] is not None and r[s]["lc"] is not None]
    sooner = sum(a[s]["lc"] < r[s]["lc"] - TIE_M for s in both)
    later = sum(a[s]["lc"] > r[s]["lc"] + TIE_M for s in both)
    col_a = sum(a[s]["collided"] for s in seeds)
    col_r = sum(r[s]["collided"] for s in seeds)

    def away(x):
        traced = [s for s in seeds if x[s]["away"] is not None]
        if not traced:
            return "-"
        went = [s for s in traced if x[s]["away"]]
        return f"{len(went)} of {len(traced)} ({sum(x[s]['lc'] is not None for s in went)})"

    return (f"| {label} | {n} | {wilson(lc_a, n)} | {wilson(lc_r, n)} | {only_a} / {only_r} (p = {sign_test(only_a, only_r):.2g}) "
            f"| {sooner} / {later} (p = {sign_test(sooner, later):.2g}) | {median([a[s]['lc'] for s in both]):.0f} / {median([r[s]['lc'] for s in both]):.0f} m "
            f"| {col_a} / {col_r} | {away(a)} / {away(r)} |")


def main():
    out, specs = sys.argv[1], sys.argv[2:]
    lines = ["# Adaptive against robust on the same seeds (`scripts/lib/payoff.py`)", "",
             "Each row: the first strategy (adaptive) against the second (robust) on the same seeds, unless the row names them.",
             f"Sooner / later: where both changed lane, the first's lane-change distance from the insertion shorter / longer by more than {TIE_M:.0f} m.",
             f"Went right: runs (of the traced ones) in which the ego went more than {AWAY_M:.0f} m to the right of its start lane's centre, away from the target; in brackets those that still changed lane.",
             "p: two-sided exact sign tests.", "",
             "| runs | seeds | first LC [95 % CI] | second LC | only first / only second changed lane | both changed: first sooner / later | LC distance, median where both changed: first / second | collisions: first / second | went right: first / second |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for spec in specs:
        dirs, label = spec.rsplit(":", 1)
        sides = []
        for side, default in zip(dirs.split("|"), ("adaptive", "robust")):
            folders, _, strategy = side.partition("@")
            sides.append(load(folders, strategy or default))
        lines.append(row(label, *sides))
    text = "\n".join(lines) + "\n"
    os.makedirs(os.path.dirname(out) or ".", exist_ok=True)
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, out)
    print(text, end="")


if __name__ == "__main__":
    main()
