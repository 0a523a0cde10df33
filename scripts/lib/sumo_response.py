"""How SUMO's drivers respond to an ego that changes lane in front of them while it is
placed by moveToXY, as lanegame places it (issue 9, item 2): a SUMO experiment, no
controller.

On motorway3 a SUMO driver F of a given type drives alone in the right lane (lane 0, where
keep-right holds it); once it has settled, the ego, remote-controlled (speed and lane-change
modes 0), is placed in the middle lane `gap` metres ahead of F's front bumper at F's speed,
held there for `HOLD_S`, then moves into F's lane at a constant lateral speed and at
constant speed, a lane change of `LC_S` seconds. Per
SUMO step the script logs F's acceleration and the ego's lateral position; it reports
when F first brakes by `BRAKE` m/s^2 or more and when it has lost `SLOWED` m/s (where the
ego's body is then, relative to F's lane), its least speed, and the least gap. Variants: F's type, the ego's left turn
signal on or off, F's `lcCooperative` (with `lcCooperativeSpeed`), the change also asked of SUMO's own lane-change
model of the ego (`changeLane`, the ego still placed by moveToXY: SUMO then asks the
blocking follower to cooperate), and a control in which the ego stays in its lane.

Usage: python sumo_response.py <motorway3 .sumocfg> <out.csv> <out.md> [seeds]
"""
import csv
import math
import sys

import libsumo as ts

BRAKE = 0.5          # m/s^2: what counts as braking
SLOWED = 1.0         # m/s: what counts as having yielded (speed lost since the ego began to move)
SETTLE_S = 20.0      # F drives alone first
LC_S = 5.0           # the ego's lane change: lane 1 centre to lane 2 centre
HOLD_S = 2.0         # the ego beside, in its own lane, before it moves
AFTER_S = 8.0        # logged after the ego is in F's lane
DT = 0.1


def lane_y(lane):
    shape = ts.lane.getShape(f"e0_{lane}")
    return shape[0][1]


def run(cfg, seed, ftype, gap, signal, cooperative, stay, request=False):
    ts.start(["sumo", "-c", cfg, "--seed", str(seed), "--no-step-log", "true"])
    try:
        y1, y2 = lane_y(1), lane_y(0)
        width = ts.lane.getWidth("e0_0")
        edge2 = y2 - width / 2 if y2 > y1 else y2 + width / 2   # F's lane edge towards lane 1
        sign = 1.0 if y2 > y1 else -1.0
        ts.vehicle.add("F", "main", typeID=ftype, departLane="0", departPos="50", departSpeed="25")
        ts.simulationStep()
        if cooperative is not None:
            # Set on the vehicle (a type's lane-change parameters set through TraCI do not
            # reach the vehicles of that type), with lcCooperativeSpeed, which defaults to
            # lcCooperative when the type is built and would otherwise keep the type's value.
            for key in ["lcCooperative", "lcCooperativeSpeed"]:
                ts.vehicle.setParameter("F", f"laneChangeModel.{key}", str(cooperative))
                assert float(ts.vehicle.getParameter("F", f"laneChangeModel.{key}")) == cooperative
        t = ts.simulation.getTime()
        while t < SETTLE_S:
            ts.simulationStep()
            t = ts.simulation.getTime()
        fx, _ = ts.vehicle.getPosition("F")       # front bumper
        v = ts.vehicle.getSpeed("F")
        length = 5.0
        ego_front = fx + gap + length
        ts.vehicle.add("ego", "main", typeID="normal", departLane="1", departPos="0", departSpeed="0")
        ts.vehicle.setSpeedMode("ego", 0)
        ts.vehicle.setLaneChangeMode("ego", 0)
        if signal:
            ts.vehicle.setSignals("ego", 1 << 1)     # VEH_SIGNAL_BLINKER_LEFT
        rows = []
        steps = int(round((HOLD_S + LC_S + AFTER_S) / DT))
        for k in range(steps + 1):
            tau = k * DT - HOLD_S
            share = 0.0 if stay else min(1.0, max(0.0, tau / LC_S))
            y = y1 + (y2 - y1) * share
            ego_front += v * DT if k > 0 else 0.0
            ts.vehicle.moveToXY("ego", "", -1, ego_front, y, 90.0, 2)
            ts.vehicle.setSpeed("ego", v)
            if request and tau >= 0 and k % 10 == 0:
                # SUMO's own lane-change model asked for the change (it informs the
                # blockers), the ego still placed by moveToXY.
                ts.vehicle.setLaneChangeMode("ego", 0b011000000101)
                ts.vehicle.changeLane("ego", 0, 2.0)
            if signal:
                ts.vehicle.setSignals("ego", 1 << 1)
            ts.simulationStep()
            fx_now, _ = ts.vehicle.getPosition("F")
            ex, ey = ts.vehicle.getPosition("ego")
            ego_edge = ey + sign * 1.0                # the ego's body edge towards F's lane (2 m wide)
            if tau < 0:
                continue
            rows.append({
                "tau_s": round(tau, 2),
                "ego_into_lane_m": round(sign * (ego_edge - edge2), 3),
                "f_accel": ts.vehicle.getAcceleration("F"),
                "f_speed": ts.vehicle.getSpeed("F"),
                "gap_m": (ex - length) - fx_now,
                "leader": (ts.vehicle.getLeader("F", 200.0) or ("", 0))[0],
                "f_lane": ts.vehicle.getLaneIndex("F"),
            })
        return v, rows
    finally:
        ts.close()


def summarise(rows):
    brake = next((r for r in rows if r["f_accel"] <= -BRAKE), None)
    v0 = rows[0]["f_speed"]
    slowed = next((r for r in rows if r["f_speed"] <= v0 - SLOWED), None)
    return {
        "slowed_tau_s": slowed["tau_s"] if slowed else "",
        "slowed_ego_into_lane_m": slowed["ego_into_lane_m"] if slowed else "",
        "brake_tau_s": brake["tau_s"] if brake else "",
        "brake_ego_into_lane_m": brake["ego_into_lane_m"] if brake else "",
        "ego_is_leader_tau_s": next((r["tau_s"] for r in rows if r["leader"] == "ego"), ""),
        "speed_lost": round(v0 - min(r["f_speed"] for r in rows), 2),
        "min_gap_m": round(min(r["gap_m"] for r in rows), 2),
        "min_accel": round(min(r["f_accel"] for r in rows), 2),
        "f_left_lane": int(any(r["f_lane"] != 0 for r in rows)),
    }


def main():
    cfg, out, table = sys.argv[1], sys.argv[2], sys.argv[3]
    seeds = int(sys.argv[4]) if len(sys.argv) > 4 else 5
    variants = []  # (F's type, gap, turn signal, lcCooperative, ego stays, change requested)
    for ftype in ["aggressive", "cautious"]:
        other = 0.0 if ftype == "cautious" else 1.0
        for gap in [10.0, 25.0]:
            variants.append((ftype, gap, False, None, False, False))
            variants.append((ftype, gap, False, None, True, False))
            variants.append((ftype, gap, True, None, False, False))
            variants.append((ftype, gap, False, None, False, True))
        variants.append((ftype, 25.0, False, other, False, False))
        variants.append((ftype, 25.0, False, other, False, True))
    records = []
    with open(out, "w", newline="") as f:
        w = None
        for (ftype, gap, signal, coop, stay, request) in variants:
            for seed in range(seeds):
                v, rows = run(cfg, seed, ftype, gap, signal, coop, stay, request)
                s = summarise(rows)
                rec = {"type": ftype, "gap_m": gap, "signal": int(signal), "lcCooperative": "" if coop is None else coop, "ego_stays": int(stay), "requested": int(request), "seed": seed, "speed": round(v, 2), **s}
                if w is None:
                    w = csv.DictWriter(f, fieldnames=list(rec))
                    w.writeheader()
                w.writerow(rec)
                records.append(rec)
    write_table(records, table, seeds)


def write_table(records, path, seeds):
    """One row per variant: medians over the seeds, and how many seeds F braked in."""
    def med(xs):
        xs = sorted(x for x in xs if x != "")
        return "-" if not xs else f"{xs[len(xs) // 2]:.2f}"
    keys = []
    for r in records:
        k = (r["type"], r["gap_m"], r["signal"], r["lcCooperative"], r["ego_stays"], r["requested"])
        if k not in keys:
            keys.append(k)
    lines = [
        f"# How SUMO drivers respond to an ego placed by moveToXY ({seeds} seeds per row; `scripts/sumo_response.sh`)",
        "",
        "| F's type | gap ahead of F | ego | turn signal | lcCooperative | change asked of SUMO's model of the ego | F braked (>= 0.5 m/s^2) in | F slowed by 1 m/s in | ego's body into F's lane then [m] | time after the ego starts moving [s] | F's hardest braking [m/s^2] | speed F lost [m/s] | F left its lane in |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for k in keys:
        rs = [r for r in records if (r["type"], r["gap_m"], r["signal"], r["lcCooperative"], r["ego_stays"], r["requested"]) == k]
        ftype, gap, signal, coop, stay, request = k
        braked = [r for r in rs if r["brake_tau_s"] != ""]
        slowed = [r for r in rs if r["slowed_tau_s"] != ""]
        lines.append(
            f"| {ftype} | {gap:.0f} m | {'stays in its lane' if stay else 'changes into F lane'} | {'on' if signal else 'off'} | {coop if coop != '' else 'type'} | {'yes' if request else 'no'} "
            f"| {len(braked)} of {len(rs)} | {len(slowed)} of {len(rs)} | {med([r['slowed_ego_into_lane_m'] for r in slowed])} | {med([r['slowed_tau_s'] for r in slowed])} "
            f"| {med([-r['min_accel'] for r in rs])} | {med([r['speed_lost'] for r in rs])} | {sum(r['f_left_lane'] for r in rs)} of {len(rs)} |"
        )
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
