"""Do SUMO's drivers signal before they move across the road? The evidence for
`core.disturbance.driver_lateral = "signalled"` (docs/choices.md): a SUMO experiment on the
bundled motorway3 flows, no controller.

Every vehicle, every SUMO step (0.1 s), for `DURATION_S` per seed: its lane, its lateral
offset in the lane, its turn signals (`getSignals`, bits 0 and 1) and its sideways speed as
a sensor reads it off the heading (`v sin(angle from the road)`). Reported per density:

- lane changes, and how many crossed a lane line with neither blinker on (at that step or
  the one before);
- how far from its lane's centre a driver is when its blinker comes on;
- at decision instants (every 0.5 s, the planner's period), in three groups by what the ego
  sees then (blinker on; blinker off but moving sideways faster than 0.2 m/s; neither), the
  sideways travel over the next second (the planner's horizon), against the driver box's
  accumulated lateral half-extents over that second: `W_m` alone 0.10 m, robust's `W_m + W_d`
  1.43 m.

Usage: python sumo_signals.py <out.md> <density:cfg>... [--seeds N]
"""
import collections
import math
import sys

import libsumo as ts

DURATION_S = 300.0
DT = 0.1
SIDEWAYS_MPS = 0.2
WM_1S, ROBUST_1S = 0.10, 0.10 + 2 * 2.0 / 3.0


def record(cfg, seed):
    ts.start(["sumo", "-c", cfg, "--seed", str(seed), "--no-step-log", "true"])
    hist = collections.defaultdict(list)
    for _ in range(int(round(DURATION_S / DT))):
        ts.simulationStep()
        for v in ts.vehicle.getIDList():
            heading = math.radians(90.0 - ts.vehicle.getAngle(v))
            hist[v].append((ts.vehicle.getPosition(v)[1], ts.vehicle.getLaneIndex(v), ts.vehicle.getLateralLanePosition(v),
                            ts.vehicle.getSignals(v) & 3, ts.vehicle.getSpeed(v) * math.sin(heading)))
    ts.close()
    return hist


def quantile(a, p):
    return a[int(p * (len(a) - 1))] if a else float("nan")


def measure(hists):
    changes = unsignalled_changes = 0
    lateral_at_signal = []
    groups = collections.defaultdict(list)
    for hist in hists:
        for h in hist.values():
            for i in range(1, len(h)):
                (_, lane0, lat0, sig0, _), (_, lane1, lat1, sig1, _) = h[i - 1], h[i]
                if lane1 != lane0:
                    changes += 1
                    unsignalled_changes += not (sig0 | sig1)
                elif sig1 and not sig0:
                    lateral_at_signal.append(abs(lat1))
            for i in range(0, len(h) - 10, 5):
                y, _, _, sig, vy = h[i]
                key = "blinker on" if sig else ("moving sideways" if abs(vy) > SIDEWAYS_MPS else "neither")
                groups[key].append(abs(h[i + 10][0] - y))
    for a in groups.values():
        a.sort()
    lateral_at_signal.sort()
    return changes, unsignalled_changes, lateral_at_signal, groups


def main():
    args = sys.argv[1:]
    seeds = 3
    if "--seeds" in args:
        k = args.index("--seeds")
        seeds = int(args[k + 1])
        del args[k:k + 2]
    out, specs = args[0], [a.split(":", 1) for a in args[1:]]
    lines = ["# Turn signals of SUMO's drivers (`scripts/sumo_signals.sh`)", "",
             f"The bundled motorway3 flows, {seeds} seeds of {DURATION_S:.0f} s each per density, every vehicle every 0.1 s.",
             "A decision instant is every 0.5 s of each vehicle; the travel is across the road over the next 1 s.",
             f"Over that second the driver box reaches across by {WM_1S:.2f} m with `W_m` alone and by {ROBUST_1S:.2f} m for robust.", "",
             "| density | lane changes | across a line with no blinker | off its lane centre when the blinker comes on: median / 99 % / max | decision instants: group | share | travel in the next 1 s: 99 % / 99.9 % / max | > 0.10 m | > 0.5 m |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for density, cfg in specs:
        changes, unsignalled, at_signal, groups = measure([record(cfg, s) for s in range(1, seeds + 1)])
        total = sum(len(a) for a in groups.values())
        first = True
        for key in ("blinker on", "moving sideways", "neither"):
            a = groups[key]
            head = (f"| {density} | {changes} | {unsignalled} | {quantile(at_signal, .5):.2f} / {quantile(at_signal, .99):.2f} / {at_signal[-1]:.2f} m"
                    if first else "| | | |")
            first = False
            over_wm = sum(x > WM_1S for x in a) / len(a)
            over_half = sum(x > 0.5 for x in a) / len(a)
            lines.append(f"{head} | {key} | {100 * len(a) / total:.1f} % | {quantile(a, .99):.2f} / {quantile(a, .999):.2f} / {a[-1]:.2f} m | {100 * over_wm:.2f} % | {100 * over_half:.2f} % |")
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
