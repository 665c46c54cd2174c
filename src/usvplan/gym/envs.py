"""Gymnasium environments on usvplan's closed loop (:class:`usvplan.sim.simulator.Simulation`).

One step is one control period of the scenario: the action is the command held for
it, and the physics, the moving obstacles, the global plan and its replans are
usvplan's own. ``reset(seed=...)`` draws a new world from that seed (or replays the
scenario given), so the same seed gives the same episode; sensing noise follows the
scenario's ``seed``.

Configuration (HighwayEnv style: :meth:`USVEnv.default_config`, overridden by the
``config`` mapping; unknown keys are an error):

* ``scenario``: a scenario (file, mapping or :class:`~usvplan.sim.scenario.Scenario`)
  replayed at every reset; ``None`` draws a world of kind ``world`` (``clutter``:
  :func:`usvplan.worlds.clutter.clutter_world`; ``traffic``: the movers of
  :func:`usvplan.worlds.dynamic.dynamic_world`, as vessels);
* ``observation``: ``{"type": "kinematics", "obstacles_count": K}`` or ``{"type":
  "lidar", "beams": n}``, ``obs_range`` [m] (:mod:`usvplan.gym.observation`);
* ``action``: ``continuous`` — ``Box(-1, 1, (2,))``: surge from ``v_min`` (-1) to
  ``v_max`` (+1), yaw rate from ``-max_yaw_rate`` (starboard) to ``+max_yaw_rate``
  (port); ``discrete`` — ``Discrete(9)``: ``3 * i + j`` is surge ``(0, v_max / 2,
  v_max)[i]`` with yaw rate ``(-max, 0, +max)[j]``;
* ``world_cache``: how many generated worlds are kept by the ``seed`` given to
  ``reset`` (default 16, a few MB each; 0: none): a seed seen again replays its world
  without drawing it (``np_random`` is left where the draw left it: the episodes are
  the same either way);
* ``reward`` weights: ``progress`` (per metre toward the goal, over the distance run at
  ``v_max`` in one step), ``time`` (each step), ``reached`` / ``collision`` (once),
  ``proximity`` (times ``1 - gap / dwa.safety_margin`` for the nearest moving obstacle
  within the margin), and with vessels ``domain`` (times the depth of own position
  inside a vessel's ship domain over its length, capped at 1) and ``port_turn``
  (times own yaw rate to port over the maximum, while giving way: COLREGs rules 14-16
  ask for a turn to starboard).

``terminated``: reached, collision, gave up or no path; ``truncated``: the scenario's
``time_limit``. ``info``: ``t`` [s] and ``outcome`` (``""`` while running); the
environment's :attr:`USVEnv.decision` is the
:class:`~usvplan.sim.simulator.Decision` (own state, snapshot, the scenario's
controller) and :attr:`USVEnv.result` the run's result once it has ended.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any, ClassVar

import gymnasium
import numpy as np
from gymnasium import spaces

from usvplan.control.base import Command, CommandStatus
from usvplan.errors import ParameterError
from usvplan.gym.observation import FEATURES, Lidar, kinematics
from usvplan.gym.rewards import Rewards
from usvplan.sim.scenario import Scenario, load_scenario
from usvplan.sim.simulator import Simulation

__all__ = ["NavigateEnv", "TrafficEnv", "USVEnv"]

_ENDS = {"reached": True, "collision": True, "gave_up": True, "no_path": True}


def _merge(base: dict[str, Any], over: Mapping[str, Any], where: str = "config") -> dict:
    out = copy.deepcopy(base)
    for key, value in over.items():
        if key not in out:
            raise ParameterError(f"{where}.{key}: unknown key ({', '.join(sorted(out))})")
        if isinstance(out[key], dict) and isinstance(value, Mapping):
            out[key] = {**out[key], **value}
        else:
            out[key] = value
    return out


class USVEnv(gymnasium.Env):
    """A usvplan scenario as a Gymnasium environment (module docs)."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 10}

    @classmethod
    def default_config(cls) -> dict[str, Any]:
        """The configuration every key of which ``config`` may override."""
        return {
            "scenario": None,
            "world": "clutter",
            "observation": {"type": "kinematics", "obstacles_count": 5, "beams": 36},
            "obs_range": None,  # [m]; None: max(20 robot_radius, 10 s at v_max)
            "action": "continuous",
            "reward": {"progress": 1.0, "time": -0.01, "reached": 10.0, "collision": -10.0,
                       "proximity": -0.5, "domain": -0.5, "port_turn": -0.2},
            "render_size": 320,
            "world_cache": 16,  # generated worlds kept by reset seed (0: none)
        }  # fmt: skip

    def __init__(self, config: Mapping[str, Any] | None = None, render_mode: str | None = None):
        self.config = _merge(self.default_config(), config or {})
        if render_mode not in (None, "rgb_array"):
            raise ParameterError(f"render_mode: expected 'rgb_array' or None, got {render_mode!r}")
        self.render_mode = render_mode
        self._fixed = (
            load_scenario(self.config["scenario"]) if self.config["scenario"] is not None else None
        )
        obs = self.config["observation"]
        if obs["type"] == "kinematics":
            k = int(obs["obstacles_count"])
            self.observation_space = spaces.Box(-1.0, 1.0, (1 + k, FEATURES), np.float32)
        elif obs["type"] == "lidar":
            self.observation_space = spaces.Box(0.0, 1.0, (int(obs["beams"]),), np.float32)
        else:
            raise ParameterError(f"observation.type: 'kinematics' or 'lidar', got {obs['type']!r}")
        if self.config["action"] == "continuous":
            self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)
        elif self.config["action"] == "discrete":
            self.action_space = spaces.Discrete(9)
        else:
            raise ParameterError(
                f"action: 'continuous' or 'discrete', got {self.config['action']!r}"
            )
        self.sim: Simulation | None = None
        self.scenario: Scenario | None = None
        self._worlds: dict[int, tuple[Scenario, dict]] = {}  # reset seed -> world, generator
        self._figure: Any = None

    # -- episode ---------------------------------------------------------------------
    def _draw_scenario(self) -> Scenario:
        if self._fixed is not None:
            return self._fixed
        from usvplan.worlds.clutter import clutter_world
        from usvplan.worlds.dynamic import dynamic_world

        kind = self.config["world"]
        if kind == "clutter":
            world = clutter_world(self.np_random)
            return load_scenario({**world.scenario, "map": world.grid})
        if kind == "traffic":
            world = dynamic_world(self.np_random)
            movers = copy.deepcopy(world.scenario["obstacles"])
            for ob in movers:  # a hull as long as the disc is wide, a third as broad
                length = 2.0 * ob.pop("radius")
                ob.update(kind="vessel", length=length, beam=length / 3.0)
            # A* for the global plan: the arenas' timed SIPP plan (and its replans while
            # running) costs seconds per episode, and a policy is told no plan anyway
            scenario = {**world.scenario, "obstacles": movers, "map": world.grid}
            return load_scenario({**scenario, "planner": "astar"})
        raise ParameterError(f"world: 'clutter' or 'traffic', got {kind!r}")

    def _scenario_for(self, seed: int | None) -> Scenario:
        """The episode's scenario: for a ``seed`` seen in the last ``world_cache`` resets
        the world drawn then (with the maps' derived fields it has cached), and
        ``np_random`` set to where that draw left it, so what follows is the same."""
        keep = int(self.config["world_cache"])
        if self._fixed is not None or seed is None or keep <= 0:
            return self._draw_scenario()
        key = int(seed)
        if key in self._worlds:
            scenario, state = self._worlds.pop(key)  # (re-inserted: the most recent)
            self.np_random.bit_generator.state = copy.deepcopy(state)
        else:
            scenario = self._draw_scenario()
            state = copy.deepcopy(self.np_random.bit_generator.state)
        self._worlds[key] = (scenario, state)
        while len(self._worlds) > keep:
            self._worlds.pop(next(iter(self._worlds)))  # the least recently used
        return scenario

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple:
        """Start an episode (a new world from ``seed`` when no scenario is configured)."""
        super().reset(seed=seed)
        self.scenario = self._scenario_for(seed)
        veh = self.scenario.vehicle
        rng = self.config["obs_range"] or max(20.0 * veh.robot_radius, 10.0 * veh.v_max)
        self._range = float(rng)
        self.sim = Simulation(self.scenario)
        obs = self.config["observation"]
        self._lidar = (
            Lidar(self.scenario.grid, int(obs["beams"]), self._range)
            if obs["type"] == "lidar"
            else None
        )
        self.rewards = Rewards(self.scenario, self.config["reward"])
        self._last = self._observed()
        self.rewards.start(self._last)
        return self._observation(self._last), self._info()

    def _observed(self) -> Any:
        """Own state, snapshot and time now (the last trace row once the run has ended)."""
        if not self.sim.done:
            d = self.sim.decision
            return d.t, d.state, d.snapshot
        from types import SimpleNamespace

        from usvplan.vehicle.model import State

        res = self.sim.result
        tr = {c: float(v[-1]) for c, v in res.trace.items()}
        state = State(tr["x"], tr["y"], tr["psi"], tr["u"], tr["v"], tr["r"])
        n = res.obstacle_tracks.shape[1]
        vel = np.array([ob.velocity(tr["t"]) for ob in self.scenario.obstacles]).reshape(n, 2)
        snap = SimpleNamespace(
            positions=res.obstacle_tracks[-1], radii=res.obstacle_radii, velocities=vel
        )
        return tr["t"], state, snap

    def _observation(self, observed: Any) -> np.ndarray:
        _, state, snap = observed
        sc = self.scenario
        if self._lidar is not None:
            return self._lidar(state, snap)
        gap = float(sc.grid.clearance([state.x, state.y])) - sc.vehicle.robot_radius
        k = int(self.config["observation"]["obstacles_count"])
        return kinematics(state, np.asarray(sc.goal), snap, gap, sc.vehicle, k, self._range)

    def _info(self) -> dict[str, Any]:
        return {"t": self._last[0], "outcome": self.sim.result.outcome if self.sim.done else ""}

    @property
    def decision(self) -> Any:
        """The present :class:`~usvplan.sim.simulator.Decision` (``None`` once ended)."""
        return self.sim.decision if self.sim is not None else None

    @property
    def result(self) -> Any:
        """The :class:`~usvplan.sim.simulator.SimResult` once the episode has ended."""
        return self.sim.result if self.sim is not None else None

    def command(self, action: Any) -> Command:
        """The :class:`~usvplan.control.base.Command` of ``action`` (module docs)."""
        veh = self.scenario.vehicle
        if self.config["action"] == "discrete":
            i, j = divmod(int(action), 3)
            return Command((0.0, 0.5 * veh.v_max, veh.v_max)[i],
                           (j - 1) * veh.omega_max, CommandStatus.OK)  # fmt: skip
        # Python floats, not a clipped array: the same values, a fraction of the time
        a0, a1 = (min(max(float(a), -1.0), 1.0) for a in np.asarray(action).reshape(2))
        surge = veh.v_min + 0.5 * (a0 + 1.0) * (veh.v_max - veh.v_min)
        return Command(surge, a1 * veh.omega_max, CommandStatus.OK)

    def action_of(self, command: Command) -> np.ndarray:
        """The continuous action whose :meth:`command` is ``command`` (within rounding)."""
        veh = self.scenario.vehicle
        a0 = 2.0 * (command.surge - veh.v_min) / (veh.v_max - veh.v_min) - 1.0
        return np.array([a0, command.omega / veh.omega_max], dtype=np.float64)

    def step(self, action: Any) -> tuple:
        """Hold ``action`` for one control period."""
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        if self.sim.done:
            raise RuntimeError("the episode has ended: call reset()")
        self.sim.step(self.command(action))
        self._last = self._observed()
        outcome = self.sim.result.outcome if self.sim.done else ""
        reward = self.rewards.step(self._last, outcome)
        terminated = outcome in _ENDS
        truncated = outcome == "timeout"
        return self._observation(self._last), float(reward), terminated, truncated, self._info()

    # -- rendering -------------------------------------------------------------------
    def render(self) -> np.ndarray | None:
        """An RGB array ``(size, size, 3)`` of the map, own ship, obstacles and goal."""
        if self.render_mode != "rgb_array" or self.sim is None:
            return None
        from usvplan.gym.render import draw

        self._figure, image = draw(self._figure, self.scenario, self._last,
                                   int(self.config["render_size"]))  # fmt: skip
        return image

    def close(self) -> None:
        """Free the rendering figure."""
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure[0])
            self._figure = None


class NavigateEnv(USVEnv):
    """``usvplan/Navigate-v0``: a generated clutter world (or any scenario), lidar."""

    @classmethod
    def default_config(cls) -> dict[str, Any]:
        """Clutter worlds, lidar observation."""
        config = super().default_config()
        config["observation"]["type"] = "lidar"
        return config


class TrafficEnv(USVEnv):
    """``usvplan/Traffic-v0``: crossing movers as vessels, kinematics, COLREGs rewards."""

    @classmethod
    def default_config(cls) -> dict[str, Any]:
        """Traffic worlds, kinematics of the 5 nearest."""
        config = super().default_config()
        config["world"] = "traffic"
        return config
