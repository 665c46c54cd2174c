"""One DWA step, usvplan vs PythonRobotics' ``dwa_control``; and the paper scenario's wall time.

Scene: 400 (v, omega) samples over a 3 s horizon at dt = 0.1 s, 20 point obstacles
(PythonRobotics' 15 of ``main()`` plus 5), robot disc of radius 1 m at (2.5, 3.0)
heading 45 deg at 0.6 m/s, goal (10, 10), PythonRobotics' limits (1 m/s,
40 deg/s, 0.2 m/s^2, 40 deg/s^2). PythonRobotics samples its window with
``v_resolution`` / ``yaw_rate_resolution`` (``v_reso`` / ``yawrate_reso`` in older
versions; every attribute is set under the name the file has, and the names set
are printed) chosen here to give 20 x 20 = 400 samples;
usvplan's sampler gives 3 + 20 x (18 + 2) = 403. usvplan sees the obstacles as
discs of radius 0 on an empty 30 m x 30 m map (so the exact static clearance is
computed too) with safety margin 0, i.e. the same collision rule.

PythonRobotics is not a dependency and nothing is fetched: pass the path of its
``PathPlanning/DynamicWindowApproach/dynamic_window_approach.py`` (from
https://github.com/AtsushiSakai/PythonRobotics) with ``--pythonrobotics PATH``;
without it only usvplan is timed.

Run::

    python benchmarks/dwa.py --pythonrobotics PATH/dynamic_window_approach.py

Timings are interleaved (usvplan, PythonRobotics, usvplan, ...) in one process;
medians and bests over the rounds are printed (on a shared machine the best is the
cleaner figure; the ratio is printed for both).
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import statistics
import time
from pathlib import Path

import numpy as np

from usvplan.control.dwa._kernels.rollout import rollout
from usvplan.control.dwa.controller import DWA, DWAParams
from usvplan.maps.grid import GridMap
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import State, VehicleParams

OBSTACLES = np.array(
    [
        [-1, -1], [0, 2], [4.0, 2.0], [5.0, 4.0], [5.0, 5.0], [5.0, 6.0], [5.0, 9.0],
        [8.0, 9.0], [7.0, 9.0], [8.0, 10.0], [9.0, 11.0], [12.0, 13.0], [12.0, 12.0],
        [15.0, 15.0], [13.0, 13.0], [3.0, 5.5], [1.5, 6.0], [6.5, 3.0], [2.0, -1.0],
        [7.0, 6.5],
    ]
)  # fmt: skip
START = (2.5, 3.0, math.pi / 4, 0.6, 0.0)
GOAL = np.array([10.0, 10.0])


def load_pythonrobotics(path: Path):
    spec = importlib.util.spec_from_file_location("pr_dwa", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.show_animation = False
    return module


# Config attributes by role: the current name first, then older ones (PythonRobotics
# renamed them; an attribute set under a name the code no longer reads is ignored
# silently and changes the peer's work, so a role with none of its names is an error).
LIMITS = {
    "max_speed": (("max_speed",), 1.0),
    "max_yaw_rate": (("max_yaw_rate", "max_yawrate"), math.radians(40)),
    "max_accel": (("max_accel",), 0.2),
    "max_delta_yaw_rate": (("max_delta_yaw_rate", "max_dyawrate"), math.radians(40)),
    "dt": (("dt",), 0.1),
    "predict_time": (("predict_time",), 3.0),
    "robot_radius": (("robot_radius",), 1.0),
}
RESOLUTIONS = {
    "v_resolution": ("v_resolution", "v_reso"),
    "yaw_rate_resolution": ("yaw_rate_resolution", "yawrate_reso"),
}
PEER_SAMPLES = 20 * 20
"""PythonRobotics' samples: 20 speeds x 20 yaw rates (usvplan's sampler gives 403)."""


def _attribute(config, role: str) -> str:
    names = LIMITS[role][0] if role in LIMITS else RESOLUTIONS[role]
    found = [name for name in names if hasattr(config, name)]
    if not found:
        raise SystemExit(
            f"PythonRobotics Config has no attribute for {role} (looked for {', '.join(names)}): "
            "this version of dynamic_window_approach.py is not supported"
        )
    return found[0]


def configure_pythonrobotics(config):
    """Set the peer's limits and resolutions by their existing names; print what was set."""
    settings = {_attribute(config, role): value for role, (_, value) in LIMITS.items()}
    a_name = _attribute(config, "max_accel")
    w_name = _attribute(config, "max_delta_yaw_rate")
    # a hair over width / 20 so that np.arange yields exactly 20 values per axis
    v_step = 2 * settings[a_name] * settings["dt"] / 20 * (1 + 1e-9)
    w_step = 2 * settings[w_name] * settings["dt"] / 20 * (1 + 1e-9)
    settings[_attribute(config, "v_resolution")] = v_step
    settings[_attribute(config, "yaw_rate_resolution")] = w_step
    for name, value in settings.items():
        setattr(config, name, value)
    print("PythonRobotics Config set: " + ", ".join(f"{k}={v:.6g}" for k, v in settings.items()))
    return config


def make_usvplan(moving: bool):
    veh = VehicleParams(
        robot_radius=1.0,
        v_min=0.0,
        v_max=1.0,
        omega_max=math.radians(40),
        a_v_max=0.2,
        a_omega_max=math.radians(40),
    )
    params = DWAParams(
        dt=0.1,
        predict_time=3.0,
        v_samples=20,
        omega_samples=18,
        safety_margin=0.0,
        static_margin=0.0,
        sensing_range=5.0,
        accelerating_samples=False,
    )
    grid = GridMap(np.zeros((60, 60), dtype=bool), resolution=0.5, origin=(-10.0, -10.0))
    dwa = DWA(params, veh, grid, control_period=0.1)
    dwa.reset(np.array([START[:2], GOAL]))
    vel = np.zeros_like(OBSTACLES, dtype=float)
    if moving:
        rng = np.random.default_rng(0)
        ang = rng.uniform(0, 2 * math.pi, len(OBSTACLES))
        vel = 0.3 * np.column_stack([np.cos(ang), np.sin(ang)])
    snap = ObstacleSnapshot(OBSTACLES.astype(float), vel, np.zeros(len(OBSTACLES)))
    state = State(START[0], START[1], START[2], START[3], 0.0, START[4])
    return dwa, state, snap


def time_call(fn, repeat: int) -> float:
    t0 = time.perf_counter()
    for _ in range(repeat):
        fn()
    return (time.perf_counter() - t0) / repeat


def kernel_only(dwa: DWA, state: State, snap: ObstacleSnapshot):
    """The rollout kernel alone on the same samples (no Python around it)."""
    ro = dwa.generator.generate(state, 1.0, snap, dwa.goal)
    args = (ro.setup, ro.samples, ro.view, ro.limits, ro.obstacles)
    return lambda: rollout(*args)


def paper_wall_time(repeat: int) -> list[float]:
    from usvplan.experiments._paths import scenario_path
    from usvplan.sim.api import simulate

    path = scenario_path("paper_dynamic.yaml")
    simulate(path)  # numba compilation / cache load
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        simulate(path)
        out.append(time.perf_counter() - t0)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pythonrobotics", type=Path, help="path of dynamic_window_approach.py")
    ap.add_argument("--rounds", type=int, default=15, help="interleaved rounds")
    ap.add_argument("--inner", type=int, default=50, help="usvplan calls per round")
    ap.add_argument("--paper-runs", type=int, default=3, help="paper scenario runs (0 = skip)")
    args = ap.parse_args()

    dwa, state, snap = make_usvplan(moving=False)
    dwa_m, state_m, snap_m = make_usvplan(moving=True)
    cmd = dwa.compute(state, snap)  # compile / load the numba cache
    dwa_m.compute(state_m, snap_m)
    kernel = kernel_only(dwa, state, snap)
    kernel()
    print(
        f"usvplan: {cmd.info['n_samples']} samples, {len(OBSTACLES)} obstacles; "
        f"chose v={cmd.surge:.3f} m/s, omega={math.degrees(cmd.omega):.2f} deg/s"
    )

    pr = None
    if args.pythonrobotics:
        pr = load_pythonrobotics(args.pythonrobotics)
        config = configure_pythonrobotics(pr.Config())
        x_pr = np.array(START, dtype=float)
        dw = pr.calc_dynamic_window(x_pr, config)
        v_step, w_step = (getattr(config, _attribute(config, role)) for role in RESOLUTIONS)
        n_pr = len(np.arange(dw[0], dw[1], v_step)) * len(np.arange(dw[2], dw[3], w_step))
        if n_pr != PEER_SAMPLES:
            raise SystemExit(f"PythonRobotics would sample {n_pr} pairs, not {PEER_SAMPLES}")
        u_pr, _ = pr.dwa_control(x_pr.copy(), config, GOAL, OBSTACLES)
        print(
            f"PythonRobotics: {n_pr} samples; chose v={u_pr[0]:.3f} m/s, "
            f"omega={math.degrees(u_pr[1]):.2f} deg/s"
        )

    ours, ours_moving, ours_kernel, theirs = [], [], [], []
    for _ in range(args.rounds):
        ours.append(time_call(lambda: dwa.compute(state, snap), args.inner))
        ours_moving.append(time_call(lambda: dwa_m.compute(state_m, snap_m), args.inner))
        ours_kernel.append(time_call(kernel, args.inner))
        if pr is not None:
            theirs.append(
                time_call(lambda: pr.dwa_control(x_pr.copy(), config, GOAL, OBSTACLES), 1)
            )

    def ms(values):
        return 1e3 * statistics.median(values)

    def best(values):
        return 1e3 * min(values)

    print("                                       median      best  [ms/step]")
    print(f"usvplan DWA.compute, static points : {ms(ours):8.3f}  {best(ours):8.3f}")
    print(f"usvplan DWA.compute, moving 0.3 m/s: {ms(ours_moving):8.3f}  {best(ours_moving):8.3f}")
    print(f"usvplan rollout kernel alone       : {ms(ours_kernel):8.3f}  {best(ours_kernel):8.3f}")
    if theirs:
        print(f"PythonRobotics dwa_control         : {ms(theirs):8.3f}  {best(theirs):8.3f}")
        print(
            f"ratio PythonRobotics / usvplan     : {ms(theirs) / ms(ours):8.0f}x "
            f"{best(theirs) / best(ours):8.0f}x"
        )
    if args.paper_runs:
        walls = paper_wall_time(args.paper_runs)
        print(
            f"paper scenario (scenarios/paper_dynamic.yaml), whole run: "
            f"{statistics.median(walls):.2f} s wall (median of {len(walls)})"
        )


if __name__ == "__main__":
    main()
