"""The rollout kernel against a brute-force evaluation of its contract.

The reference rolls the same samples out with numpy (``_trajectories``), measures
every point exactly (``GridMap.clearance`` and centre distances to the discs) and
applies the documented rules; the kernel skips points and obstacles that cannot
matter, so the two must agree wherever the contract says a value is exact.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from usvplan.control.dwa import sampler
from usvplan.control.dwa._kernels.motion import yaw_groups as _yaw_groups
from usvplan.control.dwa._kernels.rollout import _threshold, rollout
from usvplan.control.dwa._kernels.structs import (
    KernelLimits,
    ObstacleArrays,
    RolloutSetup,
    SampleSet,
)
from usvplan.control.dwa.generator import _with_braking
from usvplan.control.dwa.recovery.fallbacks import positions as _trajectories
from usvplan.maps.grid import GridMap
from usvplan.snapshot import ObstacleSnapshot
from usvplan.vehicle.model import VehicleParams

DT, N_STEPS = 0.2, 15
VEH = VehicleParams(robot_radius=0.3, v_max=1.2, omega_max=0.9, a_v_max=0.4, a_omega_max=1.5)
CLEARANCE_CAP = 0.8
STATIC_MARGIN, SAFETY, CAUTION = 0.1, 0.4, 0.5
GOAL_TOL = 0.3
EPS = 1e-7  # values this close to a threshold may fall either way: not compared


def scene(seed: int) -> dict:
    """A random map, pose, speeds, current, goal and 0-8 discs (some fast, some out of reach)."""
    rng = np.random.default_rng(seed)
    occ = rng.random((24, 24)) < 0.08
    grid = GridMap(occ, resolution=0.5)
    free = np.argwhere(grid.clearance_field > 0.6)
    cy, cx = free[rng.integers(len(free))] if len(free) else (8, 8)
    x, y = (float(c) for c in grid.cell_to_world([cx, cy]))
    m = int(rng.integers(0, 9))
    ang = rng.uniform(0, 2 * math.pi, m)
    dist = rng.uniform(0.5, 8.0, m)  # some beyond reach: culled
    u0, r0 = float(rng.uniform(0, VEH.v_max)), float(rng.uniform(-0.5, 0.5))
    vs, ws, accs = sampler.sample_window(
        u0, r0, VEH, 0.5, int(rng.integers(1, 7)), int(rng.integers(1, 8)), accelerating=True
    )
    goal_dist = rng.uniform(0.2, 3.0)
    goal_ang = rng.uniform(-math.pi, math.pi)
    if rng.random() < 0.5:  # braking copies (passage mode): first step at speed, then to rest
        braking = _with_braking(SampleSet(vs, ws, accs, VEH.v_max), VEH.a_v_max)
        vs, ws, accs = braking.surge, braking.yaw_rate, braking.accel
    return {
        "grid": grid,
        "x": x,
        "y": y,
        "psi": float(rng.uniform(-math.pi, math.pi)),
        "vs": vs,
        "ws": ws,
        "accs": accs,
        "v_top": VEH.v_max,
        "drift": tuple(rng.normal(0, 0.1, 2)) if rng.random() < 0.4 else (0.0, 0.0),
        "goal": (x + goal_dist * math.cos(goal_ang), y + goal_dist * math.sin(goal_ang)),
        "pos": np.column_stack([x + dist * np.cos(ang), y + dist * np.sin(ang)]),
        "vel": rng.normal(0, 0.6, (m, 2)),
        "radius": rng.uniform(0.05, 0.6, m),
        "active": rng.random(m) < 0.9,
        "va_moving": bool(rng.random() < 0.5),
    }


def caps(s: dict) -> tuple[float, float]:
    """(gap_cap, clear_cap) as the DWA sets them [m, hull centre]."""
    r = VEH.robot_radius
    gap_cap = r + max(
        CLEARANCE_CAP,
        STATIC_MARGIN,
        VEH.v_max**2 / (2 * VEH.a_v_max),
        VEH.omega_max**2 / (2 * VEH.a_omega_max),
    )
    return gap_cap, r + max(CLEARANCE_CAP, STATIC_MARGIN)


def run_kernel(s: dict) -> dict:
    grid, m = s["grid"], len(s["radius"])
    gap_cap, clear_cap = caps(s)
    c0 = float(grid.clearance([s["x"], s["y"]]))
    d0 = np.hypot(s["pos"][:, 0] - s["x"], s["pos"][:, 1] - s["y"]) - s["radius"]
    r_d = VEH.robot_radius + SAFETY
    setup = RolloutSetup(
        s["x"], s["y"], s["psi"], float(s["drift"][0]), float(s["drift"][1]),
        float(s["goal"][0]), float(s["goal"][1]), GOAL_TOL, DT, N_STEPS, DT * N_STEPS,
    )  # fmt: skip
    samples = SampleSet(s["vs"], s["ws"], s["accs"], float(s["v_top"]))
    limits = KernelLimits(
        gap_cap, clear_cap, s["va_moving"], VEH.a_v_max, VEH.a_omega_max,
        VEH.robot_radius + STATIC_MARGIN, c0 - 1e-9, VEH.robot_radius,
    )  # fmt: skip
    obs = ObstacleArrays(
        np.ascontiguousarray(s["pos"]).reshape(m, 2),
        np.ascontiguousarray(s["vel"]).reshape(m, 2),
        s["radius"],
        np.hypot(s["vel"][:, 0], s["vel"][:, 1]),
        np.full(m, r_d),
        d0 - 1e-9,
        np.full(m, r_d + CAUTION),
        s["active"],
        d0 <= 2.0,
        r_d,
        ObstacleSnapshot(s["pos"].reshape(m, 2), s["vel"].reshape(m, 2), s["radius"]).predict(
            setup.n_steps * setup.dt, setup.dt
        ),
        0.0,
    )
    return rollout(setup, samples, grid.kernel_view, limits, obs)._asdict()


def reference(s: dict) -> dict:
    """Every point of every sample, measured exactly; the contract applied literally."""
    grid, vs, ws, accs = s["grid"], s["vs"], s["ws"], s["accs"]
    n, m, never = vs.size, len(s["radius"]), N_STEPS + 1
    gap_cap, clear_cap = caps(s)
    hull = VEH.robot_radius
    pts = _trajectories(s["x"], s["y"], s["psi"], vs, ws, accs, s["v_top"], s["drift"], DT, N_STEPS)
    pts = np.concatenate([np.broadcast_to([s["x"], s["y"]], (n, 1, 2)), pts], axis=1)
    static = grid.clearance(pts.reshape(-1, 2)).reshape(n, N_STEPS + 1)
    k = np.arange(N_STEPS + 1)
    obs = s["pos"][:, None, :] + (k[None, :, None] * DT) * s["vel"][:, None, :]  # (m, K+1, 2)
    rel = pts[:, None, :, :] - obs[None]
    dyn = np.hypot(rel[..., 0], rel[..., 1]) - s["radius"][None, :, None]  # (n, m, K+1)
    ramp = vs[:, None] + accs[:, None] * k * DT
    speed_at = np.where(accs[:, None] > 0, np.minimum(s["v_top"], ramp), np.maximum(ramp, 0.0))
    # speed reached after step k (braking samples: down to rest)
    drift = math.hypot(*s["drift"]) * DT
    step_top = max(s["v_top"], vs.max()) * DT + drift
    sag = step_top * np.abs(ws).max() * DT / 8
    c0 = float(grid.clearance([s["x"], s["y"]]))
    ts = _threshold(VEH.robot_radius + STATIC_MARGIN, c0 - 1e-9, hull, step_top, sag)
    d0 = dyn[0, :, 0]
    speeds = np.hypot(s["vel"][:, 0], s["vel"][:, 1])
    r_d = hull + SAFETY
    thr = [_threshold(r_d, d0[j] - 1e-9, hull, step_top + speeds[j] * DT, sag) for j in range(m)]
    caution = r_d + CAUTION
    act = np.flatnonzero(s["active"])
    ref = {key: [] for key in ("lim", "stop", "static_step", "collide_step", "cap", "need", "ok")}
    for i in range(n):
        ok = True
        lim = N_STEPS
        in_goal = np.flatnonzero(np.hypot(*(pts[i, 1:] - s["goal"]).T) <= GOAL_TOL)
        if in_goal.size:
            kg = int(in_goal[0]) + 1
            brake = speed_at[i, kg] ** 2 / (2 * VEH.a_v_max)
            room = static[i, kg] - ts
            ok &= abs(room - brake) > EPS and (static[i, kg] < gap_cap or gap_cap - ts >= brake)
            if room >= brake:
                lim = kg
        ref["stop"].append(lim)
        below = np.flatnonzero(static[i, 1 : lim + 1] < ts)
        ok &= np.abs(static[i, 1 : lim + 1] - ts).min() > EPS
        ks = int(below[0]) + 1 if below.size else never
        ref["static_step"].append(ks)
        if i > 0 and ks < never:
            lim = ks
        ref["lim"].append(lim)
        hit = ks
        for j in act:
            d = dyn[i, j, 1 : lim + 1]
            ok &= np.abs(d - thr[j]).min() > EPS
            b = np.flatnonzero(d < thr[j])
            if b.size:
                hit = min(hit, int(b[0]) + 1)
        ref["collide_step"].append(hit)
        v_peak = speed_at[i].max()
        cap_i = min(
            gap_cap,
            max(
                clear_cap,
                hull + v_peak**2 / (2 * VEH.a_v_max),
                hull + ws[i] ** 2 / (2 * VEH.a_omega_max),
            ),
        )
        ref["cap"].append(cap_i)
        ref["need"].append(cap_i if s["va_moving"] else min(cap_i, clear_cap))
        ref["ok"].append(ok)
    lim = np.array(ref["lim"])
    min_static = np.array([static[i, : lim[i] + 1].min() for i in range(n)])
    min_dyn0 = np.full(m, np.inf)
    for j in act:
        min_dyn0[j] = dyn[0, j, : lim[0] + 1].min()
    triggered = s["active"] & ((d0 <= 2.0) | (min_dyn0 < r_d))
    trig = np.flatnonzero(triggered)
    min_gap = min_static.copy()
    caution_step = np.full(n, never)
    for i in range(n):
        for j in trig:
            d = dyn[i, j, : lim[i] + 1]
            min_gap[i] = min(min_gap[i], d.min())
            near = np.flatnonzero(d < caution)
            if near.size:
                caution_step[i] = min(caution_step[i], int(near[0]))
            ref["ok"][i] &= np.abs(d - caution).min() > EPS
    collide = np.array(ref["collide_step"])
    k_end = np.where((np.arange(n) == 0) | (collide == never), ref["stop"], collide)
    end_pose = np.column_stack([pts[np.arange(n), k_end], s["psi"] + ws * DT * k_end])
    return {
        "ok": np.array(ref["ok"]),
        "cap": np.array(ref["cap"]),
        "need": np.array(ref["need"]),
        "triggered": triggered,
        "min_dyn0": min_dyn0,
        "min_static": min_static,
        "min_gap": min_gap,
        "static_step": np.array(ref["static_step"]),
        "collide_step": collide,
        "caution_step": caution_step,
        "end_pose": end_pose,
    }


@given(seed=st.integers(0, 100_000))
@settings(
    max_examples=300,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
def test_rollout_matches_brute_force(seed):
    s = scene(seed)
    got, ref = run_kernel(s), reference(s)
    ok, never = ref["ok"], N_STEPS + 1
    gap_cap = caps(s)[0]
    assume(ok[0])  # sample 0 decides the trigger: an ambiguous one changes everything
    np.testing.assert_array_equal(got["triggered"], ref["triggered"])
    act = s["active"]
    np.testing.assert_allclose(got["min_dyn0"][act], ref["min_dyn0"][act], atol=1e-9)
    assert np.all(np.isinf(got["min_dyn0"][~act]))
    sel = np.flatnonzero(ok)
    for key in ("static_step", "collide_step"):
        np.testing.assert_array_equal(got[key][sel], ref[key][sel], err_msg=key)
    cap = ref["cap"][sel]
    np.testing.assert_allclose(
        np.minimum(got["min_static"][sel], cap), np.minimum(ref["min_static"][sel], cap), atol=1e-9
    )
    assert np.all(got["min_static"] <= gap_cap)
    # gap and caution: exact for sample 0 and the collision-free samples
    clear = sel[(ref["collide_step"][sel] == never) & (sel > 0)]
    need = ref["need"][clear]
    np.testing.assert_allclose(
        np.minimum(got["min_gap"][clear], need), np.minimum(ref["min_gap"][clear], need), atol=1e-9
    )
    cap0 = ref["cap"][0]
    np.testing.assert_allclose(
        min(got["min_gap"][0], cap0), min(ref["min_gap"][0], cap0), atol=1e-9
    )
    for i in [0, *clear]:
        assert got["caution_step"][i] == ref["caution_step"][i], i
    np.testing.assert_allclose(got["end_pose"][sel], ref["end_pose"][sel], atol=1e-9)


def test_yaw_groups_are_the_distinct_values_in_first_seen_order():
    ws = np.array([0.5, -0.0, 0.5, 0.0, 1.25, -0.0, 1.25, 0.5])
    table, index = _yaw_groups(ws)
    assert table.tolist() == [0.5, -0.0, 0.0, 1.25]
    assert index.tolist() == [0, 1, 0, 2, 3, 1, 3, 0]
    np.testing.assert_array_equal(table[index], ws)


@given(st.lists(st.sampled_from([0.0, 0.1, -0.1, 0.25, 1e-300, 3.0]), max_size=80))
def test_yaw_groups_round_trip(values):
    ws = np.array(values, dtype=float)
    table, index = _yaw_groups(ws)
    assert len(set(table.tolist())) == table.size or 0.0 in table  # -0.0 == 0.0 in a set
    np.testing.assert_array_equal(table[index], ws)
    assert table.size <= len(set(ws.tobytes()[8 * i : 8 * i + 8] for i in range(ws.size)))
