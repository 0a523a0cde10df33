"""The Gymnasium environment's step overhead over bare libsumo stepping, in one process.

For each seed the environment is reset twice to the same state (the bundled flow scenario:
warm-up, the ego inserted): once it is stepped `--steps` decision periods with the action
adaptive advises, once libsumo itself is stepped as many simulation steps as those periods
hold (`libsumo.simulationStep()`, the same simulation, nothing read or placed). The ratio of
the two wall times is the environment's overhead: sensing the vehicles around the ego,
placing the ego, and the decisions (adaptive's, which the belief update needs, and with
advice nominal's and robust's). Ratios, not times: this machine is noisy.

    .venv/bin/python scripts/bench_env.py [--seeds 5] [--steps 20]
"""

import argparse
import statistics
import time

import libsumo

from lanegame.gym import ACTIONS, LaneChangeEnv


def timed_env(env, seed, steps):
    _, info = env.reset(seed=seed)
    started = time.perf_counter()
    done = 0
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(ACTIONS.index(info["advice"]["adaptive"]))
        done += 1
        if terminated or truncated:
            break
    return time.perf_counter() - started, done


def timed_bare(env, seed, periods):
    env.reset(seed=seed)
    per_period = env.steps_per_decision
    started = time.perf_counter()
    for _ in range(periods * per_period):
        libsumo.simulationStep()
    return time.perf_counter() - started


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--steps", type=int, default=20, help="decision periods per seed (fewer when the episode ends)")
    args = parser.parse_args()
    print("| advice | seeds | decision periods | env / bare libsumo stepping, median [min, max] |")
    print("| --- | --- | --- | --- |")
    for advice in (False, True):
        env = LaneChangeEnv(advice=advice)
        ratios, periods = [], 0
        for seed in range(args.seeds):
            t_env, done = timed_env(env, seed, args.steps)
            t_bare = timed_bare(env, seed, done)
            ratios.append(t_env / t_bare)
            periods += done
        env.close()
        print(f"| {'on' if advice else 'off'} | {args.seeds} | {periods} | {statistics.median(ratios):.2f}x [{min(ratios):.2f}, {max(ratios):.2f}] |")


if __name__ == "__main__":
    main()
