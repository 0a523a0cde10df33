#!/usr/bin/env python3
"""Where the two collision judges disagree: every contact the geometric judge counts and SUMO's
does not, in the given runs, with the two bodies' headings to the road and whether the same
bodies would still overlap turned along the road (lane-aligned, as SUMO's own check sees them).

Each (scenario, strategy, seed) is run again with a trace (into a temporary folder) by the
lanegame binary, deterministic as the sweep's run was.

    scripts/judge_contacts.py --scenario sumo_nets/scenarios/flow-onramp.toml --strategy sumo \\
        --seeds 6001 6003 6005

Or the seeds of a sweep's records, those with a geometric contact SUMO did not count:

    scripts/judge_contacts.py --records out/experiments/flow-defaults/onramp-sumo/runs
"""
import argparse
import glob
import json
import math
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def disagreeing(records):
    """(scenario file, strategy, seed) of every record with a geometric ego contact SUMO missed."""
    runs = []
    for path in sorted(glob.glob(os.path.join(records, "*.json"))):
        with open(path, encoding="utf-8") as f:
            r = json.load(f)
        o = r.get("outcome") or {}
        if o.get("collided_geometry") and not o.get("collided"):
            runs.append((r["scenario"]["file"], r["strategy"], r["seed"]))
    return runs


def contacts(binary, scenario, strategy, seed, folder):
    """The geometric ego contacts of one traced run, with the states at the contact step."""
    record = os.path.join(folder, f"{strategy}-{seed}.json")
    args = [binary, "run", "--scenario", scenario, "--strategy", strategy, "--seed", str(seed), "--trace", "--quiet", "--record", record]
    subprocess.run(args, check=True, capture_output=True)
    with open(record, encoding="utf-8") as f:
        r = json.load(f)
    with open(record.replace(".json", ".trace.jsonl"), encoding="utf-8") as f:
        rows = [json.loads(line) for line in f]
    length, width = r["config"]["vehicle"]["length_m"], r["config"]["vehicle"]["width_m"]
    for c in r["outcome"]["collisions"]:
        if c["source"] != "geometry" or "ego" not in (c["a"], c["b"]):
            continue
        other = c["b"] if c["a"] == "ego" else c["a"]
        row = next((x for x in rows if abs(x["time_s"] - c["time_s"]) < 0.05), None)
        seen = [n for n in (row or {}).get("neighbours", []) if n["id"] == other]
        if not seen:
            yield seed, c["time_s"], other, None
            continue
        n, e = seen[0], row["ego"]
        st = n["state"]
        along = (length + n["length_m"]) / 2 - abs(st["x"] - e["x"])
        across = (width + n["width_m"]) / 2 - abs(st["y"] - e["y"])
        yield seed, c["time_s"], other, (math.degrees(e["psi"]), e["v"], math.degrees(st["psi"]), st["v"], along, across)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario")
    p.add_argument("--strategy", default="sumo")
    p.add_argument("--seeds", type=int, nargs="*", default=[])
    p.add_argument("--records", help="a sweep's runs folder: its runs with a contact only the geometric judge counted")
    p.add_argument("--lanegame", default=os.path.join(ROOT, "target", "release", "lanegame"))
    a = p.parse_args()
    runs = disagreeing(a.records) if a.records else [(a.scenario, a.strategy, s) for s in a.seeds]
    if not runs or any(r[0] is None for r in runs):
        p.error("give --records, or --scenario with --seeds")
    print("| seed | t s | other | ego: heading deg, speed m/s | other: heading deg, speed m/s | lane-aligned overlap along / across m | lane-aligned |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    apart = total = 0
    with tempfile.TemporaryDirectory() as folder:
        for scenario, strategy, seed in runs:
            for s, t, other, v in contacts(a.lanegame, scenario, strategy, seed, folder):
                total += 1
                if v is None:
                    print(f"| {s} | {t:.1f} | {other} | not in the trace at the contact step | | | |")
                    continue
                eh, ev, oh, ov, along, across = v
                overlap = along > 0 and across > 0
                apart += not overlap
                print(f"| {s} | {t:.1f} | {other} | {eh:.1f}, {ev:.2f} | {oh:.1f}, {ov:.2f} | {along:.2f} / {across:.2f} | {'overlap' if overlap else 'apart'} |")
    print(f"\n{total} contacts; turned along the road, {apart} of them apart")
    return 0


if __name__ == "__main__":
    sys.exit(main())
