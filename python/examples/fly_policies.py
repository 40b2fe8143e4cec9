#!/usr/bin/env python3
"""Three policies flying DroneRacing-v0 (the AlphaPilot final course, draw 0), plotted from above and over time:
a random one, a hand-written one that reads only the observation (fly at the next gate's centre), and the
built-in racer (drone_racing.envs.RacerPolicy, which needs keep_frames=True).

  .venv/bin/python3 python/examples/fly_policies.py [--out docs/figures/python_policies.png] [--seed 0]
"""
import argparse

import gymnasium
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import drone_racing.envs as envs  # noqa: E402  (registers DroneRacing-v0)

MASS, G = 1.0, 9.81  # kg, m/s^2 (config/vehicle/flightgoggles.yaml)


class GateSeeker:
    """Flies at 5 m/s toward the next gate's centre: a desired acceleration from the velocity error, the body z
    axis turned toward it, the yaw toward the gate. Reads only the observation (truth state, gates in body frame)."""

    def __init__(self, env, speed=5.0):
        self.env, self.speed = env.unwrapped, speed

    def __call__(self, obs, info):
        R = obs[6:15].reshape(3, 3).astype(float)  # body -> world
        v_world = R @ obs[3:6]
        gate_body = obs[18:30].reshape(4, 3).mean(axis=0)  # the next gate's centre, body frame
        to_gate = R @ gate_body
        v_want = self.speed * to_gate / max(np.linalg.norm(to_gate), 1e-6)
        a_want = 2.0 * (v_want - v_world) + [0.0, 0.0, G]
        thrust = MASS * a_want @ R[:, 2]  # along the body z axis
        z_want = R.T @ (a_want / np.linalg.norm(a_want))  # body frame
        tilt = np.cross([0.0, 0.0, 1.0], z_want)  # rotation taking body z to the wanted one
        rates = 6.0 * np.array([tilt[0], tilt[1], np.arctan2(gate_body[1], gate_body[0])])
        return self.env.action_for(np.clip(rates, -8, 8), float(np.clip(thrust, 10.0, 30.0)))


def fly(env, policy, seed):
    obs, info = env.reset(seed=seed)
    path, total = [], 0.0
    while True:
        obs, r, terminated, truncated, info = env.step(policy(obs, info))
        total += r
        path.append([info["t"], *info["frame"].position])
        if terminated or truncated:
            return np.array(path), total, info


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="docs/figures/python_policies.png")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    env = gymnasium.make("DroneRacing-v0", keep_frames=True)
    rng = np.random.default_rng(args.seed)
    policies = {"random": lambda obs, info: rng.uniform(-1, 1, 4) * [0.3, 0.3, 0.3, 1.0],
                "hand-written (gate seeker)": GateSeeker(env), "built-in racer": envs.RacerPolicy(env)}
    fig, (top, height) = plt.subplots(1, 2, figsize=(13, 5.5))
    for name, policy in policies.items():
        path, total, info = fly(env, policy, args.seed)
        label = f"{name}: {info['outcome']}, {info['gates_passed']} gates, reward {total:.1f}"
        print(label + (f", lap {info['lap_time']:.3f} s" if "lap_time" in info else ""))
        top.plot(path[:, 1], path[:, 2], label=label)
        height.plot(path[:, 0], path[:, 3], label=name)
    gates = env.unwrapped.course.race_gates()
    for k, g in enumerate(gates):
        top.plot(*np.vstack([g, g[:1]])[:, :2].T, "k-", lw=2)
        top.annotate(str(k + 1), g.mean(axis=0)[:2], textcoords="offset points", xytext=(4, 4))
    top.set(xlabel="x (m)", ylabel="y (m)", title="from above (race gates numbered)", aspect="equal")
    top.legend(fontsize=8, loc="lower left")
    height.set(xlabel="t (s)", ylabel="z (m)", title="height")
    height.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
