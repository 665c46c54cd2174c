"""Environment steps per second of usvplan.gym, against the bare simulator and CartPole.

Interleaved rounds; in each, ``--steps`` steps of every configuration with seeded
random actions, drawn before the clock starts (an episode that ends is reset from a
fresh seed):

* ``Navigate-v0`` (a clutter world, lidar of 36 beams), the target configuration
  (10 000 steps/s was asked for), timed twice: with the resets counted (what a training
  loop sees) and steps only (the resets' time left out);
* ``Navigate-v0`` with the kinematics observation (no ray casting);
* ``Traffic-v0`` (movers as vessels, kinematics, COLREGs reward terms);
* ``Simulation.step`` on the clutter world with the same commands and no observation
  or reward: the floor the environment adds to;
* ``CartPole-v1`` (Gymnasium's classic-control reference: a pure-Python step);
* ``reset`` of ``Navigate-v0`` alone: resets per second, from fresh seeds (a new world,
  its global plan) and from one seed seen before (the world kept by seed, if the code
  keeps one; the plan is made again).

Prints the median of each and the median of its ratios to CartPole in the same round.
With ``--before SRC`` every round runs in two child processes, one with
``PYTHONPATH=SRC`` (e.g. a tree of main) and one with this checkout's ``src``,
alternating which goes first, and prints both and the ratio of their CartPole ratios
(on a shared machine the load changes between processes; against the CartPole run in
the same process it mostly cancels).

Run::

    python benchmarks/gym_env.py --rounds 5 --steps 400
    git archive main src | tar -x -C /tmp/gym_before
    python benchmarks/gym_env.py --rounds 5 --steps 400 --before /tmp/gym_before/src
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

SRC = Path(__file__).resolve().parents[1] / "src"


def env_rates(env, steps: int, seed: int) -> tuple[float, float, int]:
    """(steps/s with resets, steps/s without them, resets) of seeded random actions."""
    rng = np.random.default_rng(seed)
    env.action_space.seed(seed)
    # drawn before the clock starts: Box.sample alone costs about half a usvplan step
    actions = [env.action_space.sample() for _ in range(steps)]
    env.reset(seed=seed)
    in_resets, resets = 0.0, 0
    t0 = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            r0 = time.perf_counter()
            env.reset(seed=int(rng.integers(1 << 30)))
            in_resets, resets = in_resets + time.perf_counter() - r0, resets + 1
    total = time.perf_counter() - t0
    return steps / total, steps / (total - in_resets), resets


def reset_rate(env, resets: int, seed: int, again: bool = False) -> float:
    """Resets per second: a fresh seed each, or (``again``) one seed seen before."""
    rng = np.random.default_rng(seed)
    seeds = [int(rng.integers(1 << 30)) for _ in range(resets)]
    if again:
        env.reset(seed=seeds[0])
        seeds = seeds[:1] * resets
    t0 = time.perf_counter()
    for s in seeds:
        env.reset(seed=s)
    return resets / (time.perf_counter() - t0)


def bare_rate(scenario, steps: int, seed: int) -> float:
    """``Simulation.step`` per second with random commands (restarted at an end)."""
    from usvplan.control.base import Command, CommandStatus
    from usvplan.sim.simulator import Simulation

    rng = np.random.default_rng(seed)
    veh = scenario.vehicle
    commands = [Command(veh.v_max * (a[0] + 1) / 2, a[1] * veh.omega_max, CommandStatus.OK)
                for a in rng.uniform(-1, 1, (steps, 2))]  # fmt: skip
    sim = Simulation(scenario)
    t0 = time.perf_counter()
    for command in commands:
        sim.step(command)
        if sim.done:
            sim = Simulation(scenario)
    return steps / (time.perf_counter() - t0)


def one_round(steps: int, seed: int, warm: bool) -> dict[str, float]:
    """Every configuration's rate in this process, once."""
    import gymnasium

    import usvplan.gym  # noqa: F401 (registers the environments)

    envs = {
        "Navigate-v0 lidar": gymnasium.make("usvplan/Navigate-v0"),
        "Navigate-v0 kinematics": gymnasium.make(
            "usvplan/Navigate-v0", config={"observation": {"type": "kinematics"}}
        ),
        "Traffic-v0": gymnasium.make("usvplan/Traffic-v0"),
        "CartPole-v1": gymnasium.make("CartPole-v1"),
    }
    if warm:  # numba's cache loads and first calls out of the timed part
        for env in envs.values():
            env_rates(env, 20, seed + 1000)
    out: dict[str, float] = {}
    for name, env in envs.items():
        with_resets, steps_only, resets = env_rates(env, steps, seed)
        out[name] = with_resets
        if name == "Navigate-v0 lidar":
            out[f"{name}, steps only"] = steps_only
            out[f"{name}: resets in the run"] = resets
    probe = envs["Navigate-v0 lidar"]
    out["Navigate-v0 reset (per s)"] = reset_rate(probe, 5, seed)
    out["Navigate-v0 reset, seed seen (per s)"] = reset_rate(probe, 5, seed, again=True)
    probe.reset(seed=seed)
    out["Simulation.step"] = bare_rate(probe.unwrapped.scenario, steps, seed)
    return out


def _child(src: str, steps: int, seed: int) -> dict[str, float]:
    env = {**os.environ, "PYTHONPATH": src}
    cmd = [sys.executable, __file__, "--child", "--steps", str(steps), "--seed", str(seed)]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def _table(rates: dict[str, list[float]], rounds: int) -> dict[str, float]:
    """Print each configuration's median and its median ratio to CartPole in the same
    round (the same process, a minute apart: the load of a shared machine changes by 2x
    between rounds); return those ratios."""
    cart = rates["CartPole-v1"]
    ratios = {}
    for name, values in rates.items():
        line = f"{name:>38}: {statistics.median(values):11.1f} (median of {rounds})"
        if "resets in" not in name:
            ratios[name] = statistics.median(v / c for v, c in zip(values, cart, strict=True))
            line += f", {ratios[name]:.4f}x CartPole"
        print(line)
    return ratios


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--steps", type=int, default=400)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--before", help="a source tree to compare (child processes)")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(one_round(args.steps, args.seed, warm=True)))
        return
    trees = {"before": args.before, "after": str(SRC)} if args.before else {"here": None}
    rates: dict[str, dict[str, list[float]]] = {tree: {} for tree in trees}
    for r in range(args.rounds):
        order = list(trees) if r % 2 == 0 else list(trees)[::-1]
        for tree in order:
            got = (_child(trees[tree], args.steps, r) if trees[tree]
                   else one_round(args.steps, r, warm=r == 0))  # fmt: skip
            for name, value in got.items():
                rates[tree].setdefault(name, []).append(value)
    meds = {}
    for tree in trees:
        print(f"-- {tree}" + (f" ({trees[tree]})" if trees[tree] else ""))
        meds[tree] = _table(rates[tree], args.rounds)
    if args.before:
        print("-- after / before (of the median ratios to CartPole)")
        for name, m in meds["after"].items():
            print(f"{name:>38}: {m / meds['before'][name]:.2f}x")


if __name__ == "__main__":
    main()
