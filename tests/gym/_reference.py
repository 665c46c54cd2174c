"""Seeded episodes of the usvplan environments and traces of the simulator, as arrays.

:func:`record` plays fixed action sequences (episodes that end are reset from the env's
own generator, so resets are part of it) and drives :class:`Simulation` with fixed
commands and with its own DWA. ``tests/data/gym/episodes.npz`` holds what it gave on
main at 3ac0a43, before the environment's speed-ups; ``tests/gym/test_reference.py``
asserts that the present code gives the same arrays exactly. Regenerate (only when a
change of what an agent observes is intended, and say so in the commit)::

    PYTHONPATH=src python tests/gym/_reference.py tests/data/gym/episodes.npz
"""

from __future__ import annotations

import sys

import numpy as np

CASES = {  # name: (env id, config, seed, steps)
    "lidar": ("usvplan/Navigate-v0", {}, 7, 300),
    "kinematics": ("usvplan/Navigate-v0", {"observation": {"type": "kinematics"}}, 8, 200),
    "discrete": ("usvplan/Navigate-v0", {"action": "discrete"}, 9, 120),
    "traffic": ("usvplan/Traffic-v0", {}, 10, 150),
}


def episodes(env_id: str, config: dict, seed: int, steps: int) -> dict[str, np.ndarray]:
    """Observations, rewards, terminations and truncations of ``steps`` seeded steps."""
    import gymnasium

    import usvplan.gym  # noqa: F401 (registers the environments)

    env = gymnasium.make(env_id, config=config)
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    out = {"obs": [obs], "reward": [], "terminated": [], "truncated": [], "t": []}
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        for key, value in zip(out, (obs, reward, terminated, truncated, info["t"]), strict=True):
            out[key].append(value)
        if terminated or truncated:
            obs, _ = env.reset()  # the env's own generator goes on: a new world
            out["obs"].append(obs)
    return {key: np.asarray(value) for key, value in out.items()}


def traces(seed: int, time_limit: float) -> dict[str, np.ndarray]:
    """The trace and events of a clutter world driven by random commands and by its own
    DWA, to the end (``time_limit`` [s] short, for the test's time)."""
    from usvplan.control.base import Command, CommandStatus
    from usvplan.sim.scenario import load_scenario
    from usvplan.sim.simulator import TRACE_COLUMNS, Simulation
    from usvplan.worlds.clutter import clutter_world

    world = clutter_world(np.random.default_rng(seed))
    scenario = load_scenario({**world.scenario, "map": world.grid, "time_limit": time_limit})
    veh = scenario.vehicle
    rng = np.random.default_rng(seed)
    out = {}
    for mode in ("commands", "dwa"):
        sim = Simulation(scenario)
        while not sim.done:
            a = rng.uniform(-1.0, 1.0, 2)
            cmd = Command(veh.v_max * (a[0] + 1) / 2, a[1] * veh.omega_max, CommandStatus.OK)
            sim.step(cmd if mode == "commands" else None)
        res = sim.result
        out[f"{mode}.trace"] = np.column_stack([res.trace[c] for c in TRACE_COLUMNS])
        out[f"{mode}.events"] = np.array([f"{e.t!r} {e.kind} {e.detail}" for e in res.events])
    return out


def record() -> dict[str, np.ndarray]:
    """Every case's arrays, keyed ``case.field``."""
    out = {}
    for name, case in CASES.items():
        out.update({f"{name}.{k}": v for k, v in episodes(*case).items()})
    out.update(traces(seed=7, time_limit=15.0))
    return out


if __name__ == "__main__":
    np.savez_compressed(sys.argv[1], **record())
