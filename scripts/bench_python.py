#!/usr/bin/env python3
"""Speed of DroneRacing-v0 on one core, side by side in one run (docs/python.md "Speed"): environment steps per
second (one step = one control period, 4 physics steps) of the single environment (as gymnasium.make gives it, and
unwrapped), of the vectorised environment (one C++ call for N drones) and of Gymnasium's SyncVectorEnv (a plain
Python loop over N single environments), beside the bare C++ simulator stepping the same drones (bench_sim's loop:
Simulator::setCommand + step, no observation or reward). Every drone holds the same command (level, the arming
thrust: it arms and rises slowly in front of the first gates) and starts again every 10 s of sim time (bench_sim:
"stay near the start"; the environments: max_time 10), camera off.

  .venv/bin/python3 scripts/bench_python.py [--sizes 1,16,64,256] [--steps 200000] [--repeat 5]
"""
import argparse
import time

import gymnasium
import numpy as np

import drone_racing.envs as envs
from drone_racing import core, courses

RATES, THRUST = [0.0, 0.0, 0.0], 9.9  # rad/s, N (the arming thrust; hover 9.81 N)
MAX_TIME = 10.0  # s of sim time, then a new run


def best(f, repeat):
    return min(f() for _ in range(repeat))


def timed_steps(step, n):
    t0 = time.perf_counter()
    for _ in range(n):
        step()
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="1,16,64,256")
    ap.add_argument("--steps", type=int, default=200000, help="drone steps per measurement")
    ap.add_argument("--repeat", type=int, default=5, help="measurements of each figure; the fastest is shown")
    args = ap.parse_args()
    course = courses.load()
    action = envs.DroneRacingEnv().action_for(RATES, THRUST)

    single = gymnasium.make("DroneRacing-v0", max_time=MAX_TIME)
    single.reset(seed=0)
    bare = single.unwrapped
    n = args.steps // 4

    def stepper(env):  # a plain Python loop: step, and reset when the run ended (as the vectorised env does)
        def step():
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return step

    wrapped_s = best(lambda: timed_steps(stepper(single), n), args.repeat) / n
    bare_s = best(lambda: timed_steps(stepper(bare), n), args.repeat) / n
    print(f"single environment, gymnasium.make (its wrappers): {1 / wrapped_s:10,.0f} steps/s ({wrapped_s * 1e6:.2f} us)")
    print(f"single environment, unwrapped:                     {1 / bare_s:10,.0f} steps/s ({bare_s * 1e6:.2f} us)")
    print()
    print("| N | bare C++ simulator, us per drone step | vectorised env, us per drone step (steps/s) | ratio to bare "
          "| SyncVectorEnv (Python loop), us per drone step |")
    print("|---|---|---|---|---|")
    for size in [int(s) for s in args.sizes.split(",")]:
        periods = max(1, args.steps // size)
        vec = envs.DroneRacingVectorEnv(num_envs=size, max_time=MAX_TIME)
        vec.reset(seed=0)
        actions = np.tile(action, (size, 1))
        sim_s = vec_s = float("inf")
        for _ in range(args.repeat):  # interleaved, so that both see the same load of the machine
            sim_s = min(sim_s, core.bare_loop(course, size, periods, camera=False, command=RATES + [THRUST],
                                              max_time=MAX_TIME) / (size * periods))
            vec_s = min(vec_s, timed_steps(lambda: vec.step(actions), periods) / (size * periods))
        sync = gymnasium.vector.SyncVectorEnv([lambda: gymnasium.make("DroneRacing-v0", max_time=MAX_TIME)] * size)
        sync.reset(seed=0)
        sync_periods = max(1, periods // 4)
        sync_s = best(lambda: timed_steps(lambda: sync.step(actions), sync_periods), args.repeat) / (size * sync_periods)
        print(f"| {size} | {sim_s * 1e6:.3f} | {vec_s * 1e6:.3f} ({1 / vec_s:,.0f}) | {vec_s / sim_s:.2f} | "
              f"{sync_s * 1e6:.2f} |")


if __name__ == "__main__":
    main()
