#!/usr/bin/env python3
"""Where the two collision judges disagree: every contact the geometric judge counts and SUMO's
does not, in the given runs, with the two bodies' headings to the road and whether the same
bodies would still overlap turned along the road about their centres (in the frame).
From SUMO's own FCD output of the same run (`--sumo-outputs`): the lanes SUMO has the two
cars on; whether SUMO's drawn shapes (front bumper, angle, length, width) overlap, so that the
geometric judge can be held against SUMO's shapes and not only the frame's; and whether the
bodies the cars' own models keep overlap: a SUMO driver's behind its front bumper along the
chord from its back position on its lanes to its front, as SUMO angles a car not moving
sideways (the sublane model moves a car sideways without turning it; the drawn angle adds that
of its motion), an ego driven by the planner turned by its heading (its bicycle model's). Since
commit c1e6c77 these are the bodies the geometric judge checks, so that column holds the judge
against SUMO's own output (the lane shapes by sumolib, the positions from the FCD): every
contact listed should overlap there.

Each (scenario, strategy, seed) is run again with a trace (into a temporary folder) by the
lanegame binary, deterministic as the sweep's run was.

    scripts/judge_contacts.py --scenario sumo_nets/scenarios/flow-onramp.toml --strategy sumo \\
        --seeds 6001 6003 6005

(with the project's Python, `.venv/bin/python`, which has SUMO's sumolib). Or the seeds of a
sweep's records, those with a geometric contact SUMO did not count:

    scripts/judge_contacts.py --records out/experiments/flow-defaults/onramp-sumo/runs
"""
import argparse
import glob
import xml.etree.ElementTree as ET
import json
import math
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def disagreeing(records):
    """(scenario file, strategy, seed, its `--set` arguments) of every record with a geometric
    ego contact SUMO missed (a sweep's grid values are the record's parameters)."""
    runs = []
    for path in sorted(glob.glob(os.path.join(records, "*.json"))):
        with open(path, encoding="utf-8") as f:
            r = json.load(f)
        o = r.get("outcome") or {}
        if o.get("collided_geometry") and not o.get("collided"):
            sets = [a for k, v in sorted(r.get("parameters", {}).items()) for a in ("--set", f"{k}={json.dumps(v)}")]
            runs.append((r["scenario"]["file"], r["strategy"], r["seed"], sets))
    return runs


def corners(x_front, y_front, angle_deg, length, width):
    """The four corners of a SUMO car drawn as SUMO draws it: `angle` clockwise from north,
    the body behind its front bumper."""
    a = math.radians(angle_deg)
    fx, fy = math.sin(a), math.cos(a)  # unit heading
    lx, ly = -fy, fx  # unit left
    cx, cy = x_front - fx * length / 2, y_front - fy * length / 2
    return [(cx + sx * fx * length / 2 + sy * lx * width / 2, cy + sx * fy * length / 2 + sy * ly * width / 2)
            for sx, sy in ((1, 1), (1, -1), (-1, -1), (-1, 1))]


def overlap(p, q):
    """Whether two convex polygons overlap (separating axis test)."""
    for poly in (p, q):
        for i in range(len(poly)):
            (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % len(poly)]
            nx, ny = y1 - y2, x2 - x1
            a = [nx * x + ny * y for x, y in p]
            b = [nx * x + ny * y for x, y in q]
            if max(a) <= min(b) or max(b) <= min(a):
                return False
    return True


def point_along(shape, offset):
    """The point `offset` metres along a lane's shape, on its first segment's line before it and
    its last one's past its end."""
    segs = [(p, q) for p, q in zip(shape, shape[1:]) if math.dist(p, q) > 1e-9]
    def on(seg, k):
        (x1, y1), (x2, y2) = seg
        n = math.dist(seg[0], seg[1])
        return x1 + (x2 - x1) * k / n, y1 + (y2 - y1) * k / n
    if offset <= 0:
        return on(segs[0], offset)
    for seg in segs:
        n = math.dist(*seg)
        if offset <= n:
            return on(seg, offset)
        offset -= n
    return on(segs[-1], math.dist(*segs[-1]) + offset)


def lanes_before(net):
    """lane id -> the lanes leading into it (an internal lane where the connection has one)."""
    before = {}
    for edge in net.getEdges(withInternal=True):
        for lane in edge.getLanes():
            for c in lane.getOutgoing():
                via, to = c.getViaLaneID(), c.getToLane().getID()
                for a, b in ((lane.getID(), via), (via, to)) if via else ((lane.getID(), to),):
                    if a not in before.setdefault(b, []):
                        before[b].append(a)
    return before


def points_at(net, before, lane, pos, depth=4):
    """The points at lane position `pos` (SUMO's metres) of `lane`: one, or for a position before
    its start one on each way back through the lanes before it."""
    l = net.getLane(lane)
    shape = l.getShape()
    scale = sum(math.dist(p, q) for p, q in zip(shape, shape[1:])) / l.getLength()
    ways = before.get(lane, []) if pos < 0 and depth > 0 else []
    if not ways:
        return [point_along(shape, pos * scale)]
    return [p for b in ways for p in points_at(net, before, b, net.getLane(b).getLength() + pos, depth - 1)]


def body_angle(net, before, lane, pos, length, drawn):
    """SUMO's angle (clockwise from north) of a car not moving sideways with its front at `pos` on
    `lane`: the chord from its back position (on the lanes before where it spans two) to its
    front; where ways merge behind it, the one nearest the drawn angle."""
    l = net.getLane(lane)
    shape = l.getShape()
    scale = sum(math.dist(p, q) for p, q in zip(shape, shape[1:])) / l.getLength()
    fx, fy = point_along(shape, pos * scale)
    angles = [math.degrees(math.atan2(fx - bx, fy - by)) for bx, by in points_at(net, before, lane, pos - length)]
    return min(angles, key=lambda a: abs((a - drawn + 180) % 360 - 180))


def net_of(outputs):
    """SUMO's network of a run, named in the header of its collision output."""
    try:
        import sumolib
    except ImportError:
        sys.exit("judge_contacts.py: needs sumolib (installed with eclipse-sumo by scripts/setup.sh): run it with .venv/bin/python")
    head = open(os.path.join(outputs, "collisions.xml"), encoding="utf-8").read(20000)
    name = head.split('<net-file value="', 1)[1].split('"', 1)[0]
    return sumolib.net.readNet(os.path.join(ROOT, name), withInternal=True)


def fcd_steps(fcd, times):
    """SUMO's FCD output at the given times, in one pass: time stamp -> vehicle id -> attributes."""
    wanted, steps = {f"{t:.2f}" for t in times}, {}
    for _, el in ET.iterparse(fcd):
        if el.tag == "timestep":
            if el.get("time") in wanted:
                steps[el.get("time")] = {v.get("id"): dict(v.attrib) for v in el}
                if len(steps) == len(wanted):
                    break
            el.clear()
    return steps


def sumo_view(cars, net, ids, sizes, turned):
    """From SUMO's FCD step `cars`: each car's lane, and whether their drawn shapes and the
    bodies of their models (along their lanes, but for the ids in `turned`) overlap."""
    if any(i not in cars for i in ids):
        return None
    xy = {i: (float(cars[i]["x"]), float(cars[i]["y"])) for i in ids}
    drawn = [corners(*xy[i], float(cars[i]["angle"]), *sizes[i]) for i in ids]
    before = lanes_before(net)
    def angle(i):
        c = cars[i]
        return float(c["angle"]) if i in turned else body_angle(net, before, c["lane"], float(c["pos"]), sizes[i][0], float(c["angle"]))
    aligned = [corners(*xy[i], angle(i), *sizes[i]) for i in ids]
    return [cars[i]["lane"] for i in ids], overlap(*drawn), overlap(*aligned)


def contacts(binary, scenario, strategy, seed, sets, folder):
    """The geometric ego contacts of one traced run, with the states at the contact step."""
    record = os.path.join(folder, f"{strategy}-{seed}.json")
    args = [binary, "run", "--scenario", scenario, "--strategy", strategy, "--seed", str(seed), *sets, "--trace", "--quiet",
            "--record", record, "--sumo-outputs"]
    subprocess.run(args, check=True, capture_output=True)
    outputs = record.replace(".json", ".sumo")
    fcd, net = os.path.join(outputs, "fcd.xml"), net_of(outputs)
    with open(record, encoding="utf-8") as f:
        r = json.load(f)
    with open(record.replace(".json", ".trace.jsonl"), encoding="utf-8") as f:
        rows = [json.loads(line) for line in f]
    length, width = r["config"]["vehicle"]["length_m"], r["config"]["vehicle"]["width_m"]
    geometric = [c for c in r["outcome"]["collisions"] if c["source"] == "geometry" and "ego" in (c["a"], c["b"])]
    steps = fcd_steps(fcd, [c["time_s"] for c in geometric])
    for c in geometric:
        other = c["b"] if c["a"] == "ego" else c["a"]
        row = next((x for x in rows if abs(x["time_s"] - c["time_s"]) < 0.05), None)
        seen = [n for n in (row or {}).get("neighbours", []) if n["id"] == other]
        if not seen:
            yield seed, c["time_s"], other, None, None
            continue
        n, e = seen[0], row["ego"]
        st = n["state"]
        along = (length + n["length_m"]) / 2 - abs(st["x"] - e["x"])
        across = (width + n["width_m"]) / 2 - abs(st["y"] - e["y"])
        sizes = {"ego": (length, width), other: (n["length_m"], n["width_m"])}
        yield (seed, c["time_s"], other, (math.degrees(e["psi"]), e["v"], math.degrees(st["psi"]), st["v"], along, across),
               sumo_view(steps.get(f"{c['time_s']:.2f}", {}), net, ["ego", other], sizes, [] if strategy == "sumo" else ["ego"]))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario")
    p.add_argument("--strategy", default="sumo")
    p.add_argument("--seeds", type=int, nargs="*", default=[])
    p.add_argument("--records", help="a sweep's runs folder: its runs with a contact only the geometric judge counted")
    p.add_argument("--lanegame", default=os.path.join(ROOT, "target", "release", "lanegame"))
    a = p.parse_args()
    if not a.records and not (a.scenario and a.seeds):
        p.error("give --records, or --scenario with --seeds")
    runs = disagreeing(a.records) if a.records else [(a.scenario, a.strategy, s, []) for s in a.seeds]
    if not runs:
        print(f"no run in {a.records} has a contact that only the geometric judge counted")
        return
    print("| strategy | seed | t s | other | ego: heading deg, speed m/s | other: heading deg, speed m/s | lane-aligned overlap along / across m "
          "| lane-aligned | SUMO's lanes: ego / other | SUMO's drawn shapes | the models' bodies |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    apart = total = drawn = model = same_edge = 0
    with tempfile.TemporaryDirectory() as folder:
        for scenario, strategy, seed, sets in runs:
            for s, t, other, v, view in contacts(a.lanegame, scenario, strategy, seed, sets, folder):
                total += 1
                if v is None:
                    print(f"| {strategy} | {s} | {t:.1f} | {other} | not in the trace at the contact step | | | | | | |")
                    continue
                eh, ev, oh, ov, along, across = v
                aligned = along > 0 and across > 0
                apart += not aligned
                lanes, shapes, bodies = view if view else (["?", "?"], None, None)
                drawn += bool(shapes)
                model += bool(bodies)
                same_edge += aligned and lanes[0].rsplit("_", 1)[0] == lanes[1].rsplit("_", 1)[0]
                print(f"| {strategy} | {s} | {t:.1f} | {other} | {eh:.1f}, {ev:.2f} | {oh:.1f}, {ov:.2f} | {along:.2f} / {across:.2f} "
                      f"| {'overlap' if aligned else 'apart'} | {lanes[0]} / {lanes[1]} | {'overlap' if shapes else 'apart' if view else '?'} "
                      f"| {'overlap' if bodies else 'apart' if view else '?'} |")
    print(f"\n{total} contacts; turned along the road, {apart} of them apart; SUMO's drawn shapes overlap in {drawn}, "
          f"the models' bodies in {model}; of the {total - apart} that overlap turned along the road, {same_edge} "
          f"have both cars on one edge by SUMO")
    return 0


if __name__ == "__main__":
    sys.exit(main())
