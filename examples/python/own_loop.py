"""Drive an ego through a SUMO motorway with lanegame's planner, from a plain libsumo loop.

The ego enters the middle lane of the bundled three-lane motorway (sumo_nets/motorway3)
among SUMO's own drivers at 800 vehicles per hour per lane, and must reach the left lane.
Every decision period the script reads the vehicles around it from SUMO, asks the planner
(adaptive, with the motorway settings of the bundled flow.toml), integrates the chosen
acceleration and steering with a kinematic bicycle model, and places the ego with
moveToXY, as a SUMO user would drive any external controller.

    .venv/bin/python examples/python/own_loop.py [--seed 0] [--steps 400]

On this net the road frame is SUMO's: the route starts at x = 0 and runs along +x; its
right edge is at y = -5.25 (lane 0's centre at -3.5, 3.5 m lanes), so road y = SUMO y + 5.25.
"""

import argparse
import math
import os

import libsumo

import lanegame

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CONFIG = os.path.join(ROOT, "sumo_nets", "motorway3", "flow_800.sumocfg")
RIGHT_EDGE_Y = -5.25
EGO = "ego"


def to_road(vehicle):
    """A vehicle as the planner takes it: its centre and heading in the road frame."""
    x, y = libsumo.vehicle.getPosition(vehicle)  # the front bumper's centre
    heading = math.radians(90.0 - libsumo.vehicle.getAngle(vehicle))  # SUMO: degrees clockwise from north
    length = libsumo.vehicle.getLength(vehicle)
    return {
        "id": vehicle,
        "x": x - 0.5 * length * math.cos(heading),
        "y": y - 0.5 * length * math.sin(heading) - RIGHT_EDGE_Y,
        "heading": heading,
        "speed": libsumo.vehicle.getSpeed(vehicle),
        "length": length,
        "width": libsumo.vehicle.getWidth(vehicle),
        "signalling": bool(libsumo.vehicle.getSignals(vehicle) & 0b11),
    }


def bicycle(state, accel, steer, dt):
    """The kinematic bicycle model (centre of mass midway between the axles)."""
    half = 0.5 * state["length"]
    beta = math.atan(0.5 * math.tan(steer))
    speed = max(0.0, state["speed"] + accel * dt)
    return dict(
        state,
        x=state["x"] + state["speed"] * math.cos(state["heading"] + beta) * dt,
        y=state["y"] + state["speed"] * math.sin(state["heading"] + beta) * dt,
        heading=state["heading"] + state["speed"] / half * math.sin(beta) * dt,
        speed=speed,
    )


def main():
    args = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    args.add_argument("--seed", type=int, default=0)
    args.add_argument("--steps", type=int, default=400, help="simulation steps after the ego enters (0.1 s each)")
    a = args.parse_args()

    planner = lanegame.Planner(lanegame.bundled_scenario("flow.toml"), strategy="adaptive")
    libsumo.start(["sumo", "-c", CONFIG, "--seed", str(a.seed), "--no-step-log", "true"])
    try:
        for _ in range(1200):  # two minutes of warm-up: the motorway fills
            libsumo.simulationStep()
        libsumo.vehicle.add(EGO, "main", typeID="DEFAULT_VEHTYPE", departLane="1", departPos="800", departSpeed="max")
        libsumo.simulationStep()
        libsumo.vehicle.setSpeedMode(EGO, 0)
        libsumo.vehicle.setLaneChangeMode(EGO, 0)
        dt = libsumo.simulation.getDeltaT()
        every = round(planner.decision_period_s / dt)
        ego = to_road(EGO)
        command = {"acceleration": 0.0, "steering": 0.0}
        lane = 1
        for k in range(a.steps):
            now = libsumo.simulation.getTime()
            if k % every == 0:
                others = [to_road(v) for v in libsumo.vehicle.getIDList() if v != EGO]
                command = planner.decide(now, {key: ego[key] for key in ("x", "y", "heading", "speed", "length", "width")}, others)
            ego = bicycle(ego, command["acceleration"], command["steering"], dt)
            front_x = ego["x"] + 0.5 * ego["length"] * math.cos(ego["heading"])
            front_y = ego["y"] + 0.5 * ego["length"] * math.sin(ego["heading"]) + RIGHT_EDGE_Y
            libsumo.vehicle.moveToXY(EGO, "", -1, front_x, front_y, 90.0 - math.degrees(ego["heading"]), keepRoute=2)
            libsumo.vehicle.setSpeed(EGO, ego["speed"])
            libsumo.simulationStep()
            if EGO in libsumo.simulation.getCollidingVehiclesIDList():
                print(f"t = {now:.1f} s: collision")
                return 1
            lane = int(ego["y"] // 3.5)
            if lane == 2 and abs(ego["y"] - 8.75) < 0.5:
                print(f"t = {now:.1f} s: in the left lane at x = {ego['x']:.1f} m, {ego['speed'] * 3.6:.0f} km/h")
                return 0
        print(f"no lane change in {a.steps} steps; the ego is in lane {lane} at x = {ego['x']:.1f} m")
        return 0
    finally:
        libsumo.close()


if __name__ == "__main__":
    raise SystemExit(main())
