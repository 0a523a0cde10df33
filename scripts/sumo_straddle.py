#!/usr/bin/env python3
"""Does SUMO count a contact between a car placed by moveToXY across a lane line and a car
passing it in the next lane? (issue 21, item 5: the contacts SUMO misses, results/hard-traffic/
judges.md.) On highway3 (4 m lanes, the line between lanes 0 and 1 at y = -2): S stands with
its left side `over` m into lane 1, placed by moveToXY every step; M passes it in lane 1 at
13 m/s with its right side on the line (lateral alignment "right"), driven by SUMO or placed
by moveToXY. Prints, per case, the steps in which the two bodies overlap, SUMO's collisions,
and S's lane and lateral position by SUMO.

Usage: .venv/bin/python scripts/sumo_straddle.py   (output: results/hard-traffic/sumo-straddle.txt)
"""
import os

import libsumo as traci

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

def trial(over_m, passer_remote):
    traci.start(["sumo", "-c", os.path.join(ROOT, "sumo_nets/highway3/bare.sumocfg"), "--seed", "1"])
    traci.vehicle.add("S", "main", typeID="normal", departPos="500", departLane="0")
    traci.vehicle.add("M", "main", typeID="normal", departPos="420", departLane="1", departSpeed="13")
    traci.simulationStep()
    # S: standing, its left side `over_m` over the line between lanes 0 and 1 (y = -2).
    y_s = -2.0 - 1.0 + over_m
    traci.vehicle.setSpeedMode("S", 0)
    traci.vehicle.setLateralAlignment("M", "right")  # M's right side on the line (4 m lanes, 2 m cars)
    seen = []
    overlap_steps = 0
    for _ in range(150):
        traci.vehicle.moveToXY("S", "", -1, 502.5, y_s, 90.0, 2)  # front bumper at 502.5 (centre 500)
        if passer_remote:
            x, _ = traci.vehicle.getPosition("M")
            traci.vehicle.moveToXY("M", "", -1, x + 1.3, -1.0, 90.0, 2)
        traci.simulationStep()
        xs, ys = traci.vehicle.getPosition("S")
        xm, ym = traci.vehicle.getPosition("M")
        # both drawn east (angle 90): bodies from the front bumper back 5 m, 2 m wide
        if xm > xs - 5 and xm - 5 < xs and abs(ym - ys) < 2.0:
            overlap_steps += 1
        for c in traci.simulation.getCollisions():
            seen.append((traci.simulation.getTime(), c.collider, c.victim, c.type))
    lat_s = traci.vehicle.getLateralLanePosition("S"), traci.vehicle.getLaneID("S")
    traci.close()
    return overlap_steps, len(seen), lat_s


for over in (0.3, 1.2):
    for remote in (False, True):
        steps, collisions, (lat, lane) = trial(over, remote)
        print(f"S {over} m over the line (its centre on {lane}, {lat:+.1f} m from that lane's centre), M "
              f"{'placed by moveToXY' if remote else 'driven by SUMO'}: bodies overlap in {steps} steps, "
              f"SUMO's collisions {collisions}")
