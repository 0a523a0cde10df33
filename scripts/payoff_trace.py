#!/usr/bin/env python3
"""Why the classification does not pay on the merge at aggressive share 0.2 (issue 21, item
4): the seeds where adaptive with its belief frozen at the prior merged and the classifying
adaptive did not (hard-traffic, merge-share-0.2, seeds 9100-9159) run again with traces, both
variants. For each, at the moment the frozen ego starts across into lane 0 (its centre past
y = -1 m) and in the 3 s before, the drivers within 40 m of the classifying ego that it holds
for aggressive (P0 >= 0.8) then, their ground truth, and their box against the prior's. The
intervention beside it (results/payoff-boxes): the classifying ego with its boxes capped at the
prior's (`core.disturbance.driver_p0_max = 0.5`), whether it merged and how far along the road
it was then against the frozen ego.

Usage: scripts/payoff_trace.py [SEED...]   (default: the seven seeds of results/hard-traffic)
"""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LANEGAME = ROOT / "target/release/lanegame"
SEEDS = [9109, 9110, 9126, 9132, 9141, 9142, 9143]
FROZEN = ["--set", "core.belief.update=paper", "--set", "core.belief.delta_p=0.0"]
CAPPED = ["--set", "core.disturbance.driver_p0_max=0.5"]
VARIANTS = (("classified", []), ("frozen", FROZEN), ("capped", CAPPED))


def rows(path):
    return [json.loads(line) for line in open(path)]


def run_traced(work, variants, seed, share=0.2):
    """Runs adaptive on the merge at 1200 veh/h/lane and aggressive share `share` with traces,
    one run per (name, extra arguments) of `variants` at once, into `work/<name>-<seed>.json`."""
    common = ["--scenario", str(ROOT / "sumo_nets/scenarios/flow-onramp.toml"), "--strategy", "adaptive",
              "--set", f"flow.aggressive_share={share}", "--set", "flow.density_veh_h_lane=1200", "--trace", "--quiet"]
    runs = [subprocess.Popen([LANEGAME, "run", *common, "--seed", str(seed), "--record", work / f"{v}-{seed}.json", *extra])
            for v, extra in variants]
    if any(p.wait() for p in runs):
        sys.exit(f"payoff_trace: a run of seed {seed} failed")


def starts_across(trace):
    """When the ego's centre first passes y = -1 m after its insertion: it starts into lane 0."""
    return next(r["time_s"] for r in trace if r["ego"]["y"] > -1.0 and r["time_s"] > 121)


def ego_at(trace, t):
    return next(r["ego"] for r in trace if abs(r["time_s"] - t) < 0.05)


def main():
    seeds = [int(a) for a in sys.argv[1:]] or SEEDS
    work = Path(tempfile.mkdtemp(prefix="payoff."))
    for seed in seeds:
        run_traced(work, VARIANTS, seed)
    print("| seed | classified merged | frozen merged | frozen starts across | classifying ego's y then "
          "| held for aggressive within 40 m (P0 >= 0.8): truth, box along x across (m) | the prior's box "
          "| capped merged | capped ego then: x ahead of the frozen one, speed |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    wrong = total = 0
    capped_merged = []
    for seed in seeds:
        rec = {v: json.load(open(work / f"{v}-{seed}.json")) for v, _ in VARIANTS}
        merged = {v: rec[v]["outcome"]["lane_change"] is not None for v in rec}
        capped_merged.append(merged["capped"])
        frozen, classified = rows(work / f"frozen-{seed}.trace.jsonl"), rows(work / f"classified-{seed}.trace.jsonl")
        t0 = starts_across(frozen)
        held, prior_box = {}, None
        for r in frozen:
            if r.get("decision") and t0 - 3 <= r["time_s"] <= t0:
                prior_box = prior_box or next((f["box_m"] for f in r["decision"]["forecasts"]), None)
        y_then = ego_at(classified, t0)["y"]
        capped, frozen_then = ego_at(rows(work / f"capped-{seed}.trace.jsonl"), t0), ego_at(frozen, t0)
        for r in classified:
            if not r.get("decision") or not t0 - 3 <= r["time_s"] <= t0:
                continue
            boxes = {f["id"]: f["box_m"] for f in r["decision"]["forecasts"]}
            for n in r["neighbours"]:
                if abs(n["state"]["x"] - r["ego"]["x"]) < 40 and n["p0"] >= 0.8 and n["id"] in boxes:
                    held[n["id"]] = boxes[n["id"]]
        truth = rec["classified"]["beliefs"]
        cells = []
        for i, box in sorted(held.items()):
            kind = truth[i]["kind"] if i in truth else "?"
            total += 1
            wrong += kind == "cautious"
            cells.append(f"{i} {kind}, {box[0]:.2f} x {box[1]:.2f}")
        prior = f"{prior_box[0]:.2f} x {prior_box[1]:.2f}" if prior_box else "-"
        print(f"| {seed} | {'yes' if merged['classified'] else 'no'} | {'yes' if merged['frozen'] else 'no'} | {t0:.1f} s "
              f"| {y_then:.2f} m | {'; '.join(cells) or '-'} | {prior} | {'yes' if merged['capped'] else 'no'} "
              f"| {capped['x'] - frozen_then['x']:+.0f} m, {capped['v']:.1f} m/s (frozen {frozen_then['v']:.1f}) |")
    print(f"\n{total} drivers held for aggressive near the merge, {wrong} of them cautious by ground truth; "
          f"with its boxes capped at the prior's the classifying ego merged in {sum(capped_merged)} of {len(seeds)}")


if __name__ == "__main__":
    main()
