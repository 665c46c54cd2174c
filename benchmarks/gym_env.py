"""Environment steps per second of usvplan.gym, against the bare simulator and CartPole.

Interleaved rounds; in each, ``--steps`` steps of every configuration with seeded
random actions (an episode that ends is reset, and the reset is counted in the time):

* ``Navigate-v0`` (a clutter world, lidar of 36 beams), the target configuration
  (10 000 steps/s was asked for);
* ``Navigate-v0`` with the kinematics observation (no ray casting);
* ``Traffic-v0`` (movers as vessels, kinematics, COLREGs reward terms);
* ``Simulation.step`` on the clutter world with the same commands and no observation
  or reward: the floor the environment adds to;
* ``CartPole-v1`` (Gymnasium's classic-control reference: a pure-Python step).

Prints the median steps per second of each and the ratios to the bare simulator.

Run::

    python benchmarks/gym_env.py --rounds 5 --steps 400
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium
import numpy as np

import usvplan.gym  # noqa: F401 (registers the environments)
from usvplan.control.base import Command, CommandStatus
from usvplan.sim.simulator import Simulation


def env_rate(env, steps: int, seed: int) -> float:
    rng = np.random.default_rng(seed)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset(seed=int(rng.integers(1 << 30)))
    return steps / (time.perf_counter() - t0)


def bare_rate(scenario, steps: int, seed: int) -> float:
    rng = np.random.default_rng(seed)
    veh = scenario.vehicle
    sim = Simulation(scenario)
    t0 = time.perf_counter()
    for _ in range(steps):
        a = rng.uniform(-1, 1, 2)
        sim.step(Command(veh.v_max * (a[0] + 1) / 2, a[1] * veh.omega_max, CommandStatus.OK))
        if sim.done:
            sim = Simulation(scenario)
    return steps / (time.perf_counter() - t0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--steps", type=int, default=400)
    args = parser.parse_args()
    envs = {
        "Navigate-v0 lidar": gymnasium.make("usvplan/Navigate-v0"),
        "Navigate-v0 kinematics": gymnasium.make(
            "usvplan/Navigate-v0", config={"observation": {"type": "kinematics"}}
        ),
        "Traffic-v0": gymnasium.make("usvplan/Traffic-v0"),
        "CartPole-v1": gymnasium.make("CartPole-v1"),
    }
    probe = envs["Navigate-v0 lidar"]
    probe.reset(seed=1)
    scenario = probe.unwrapped.scenario
    rates = {name: [] for name in [*envs, "Simulation.step"]}
    for r in range(args.rounds):
        for name, env in envs.items():
            rates[name].append(env_rate(env, args.steps, seed=r))
        rates["Simulation.step"].append(bare_rate(scenario, args.steps, seed=r))
    floor = statistics.median(rates["Simulation.step"])
    for name, values in rates.items():
        med = statistics.median(values)
        print(f"{name:>24}: {med:9.0f} steps/s (median of {args.rounds}), "
              f"{med / floor:.2f}x Simulation.step")  # fmt: skip


if __name__ == "__main__":
    main()
