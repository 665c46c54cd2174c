"""Closed loop with ``colregs_cost`` alone, on the Imazu cases, judged independently.

Not the DWA: a minimal stand-in (constant-command arcs of a unicycle, the speed
within a window of +-0.1 m/s per 0.5 s step, 1-2 m/s, yaw rate within +-15 deg/s,
a 10 s horizon, a new command every 0.5 s, the goal bearing as the only other cost)
so that the COLREGs cost can be checked in closed loop before it becomes a critic of
the DWA registry. Every step the
``EncounterTracker`` is updated with the targets' true states.

    python benchmarks/colregs_critic_loop.py [--cases 1:23]
"""

from __future__ import annotations

import argparse
import math
import time
from types import SimpleNamespace

import numpy as np

from usvplan.colregs import (
    ColregsParams,
    CostParams,
    Encounters,
    EncounterTracker,
    Targets,
    colregs_cost,
)
from usvplan.colregs.imazu import ImazuScale, imazu_targets
from usvplan.experiments.imazu import judge_run

SC = ImazuScale()
DT, HORIZON, STEP = 0.5, 10.0, 0.1
OMEGA = np.radians(np.linspace(-15, 15, 31))
ACCEL = 0.2  # [m/s^2]
TIMES = np.arange(DT, HORIZON + 1e-9, DT)


def arcs(x, y, psi, u_now):
    speeds = np.clip(u_now + ACCEL * DT * np.array([-1.0, 0.0, 1.0]), 0.5 * SC.own_speed,
                     SC.own_speed)  # fmt: skip
    u, w = (a.ravel() for a in np.meshgrid(speeds, OMEGA, indexing="ij"))
    head = psi + w[:, None] * TIMES[None]
    straight = np.abs(w) < 1e-12
    r = np.where(straight, 0.0, u / np.where(straight, 1.0, w))[:, None]
    dx = np.where(
        straight[:, None], u[:, None] * TIMES * math.cos(psi), r * (np.sin(head) - math.sin(psi))
    )
    dy = np.where(straight[:, None], u[:, None] * TIMES * math.sin(psi),
                  -r * (np.cos(head) - math.cos(psi)))  # fmt: skip
    return np.stack([x + dx, y + dy], -1), head, u, w


def run(case):
    """Drive Imazu ``case``; return the judge's verdicts and the end time [s]."""
    return run_targets(imazu_targets(case, SC))


def run_targets(tg):
    """Drive own ship of the Imazu set-up among constant-velocity targets (dicts)."""
    half = SC.map_size / 2
    x, y, psi = half, half - SC.own_speed * SC.tcpa, math.pi / 2
    goal = np.array([half, half + SC.own_speed * SC.tcpa])
    tracker = EncounterTracker(ColregsParams())
    cp = CostParams(own_length=SC.own_length, own_beam=SC.own_beam)
    trace = {k: [] for k in ("t", "x", "y", "psi")}
    t, u, w = 0.0, SC.own_speed, 0.0
    while t < 4 * SC.tcpa and math.hypot(goal[0] - x, goal[1] - y) > 5.0:
        if round(t / DT, 6) == round(t / DT):
            pos = np.array([g["start"] + t * g["velocity"] for g in tg])
            course = np.array([g["course"] for g in tg])
            speed = np.array([g["speed"] for g in tg])
            kind, role = tracker.update(t, (x, y, psi, u), [g["name"] for g in tg], pos, course,
                                        speed)  # fmt: skip
            none = SimpleNamespace(own_course_start=psi)
            start = np.array([(tracker.active(g["name"]) or none).own_course_start for g in tg])
            length = np.array([g["length"] for g in tg])
            beam = np.array([g["beam"] for g in tg])
            targets = Targets(pos[:, 0], pos[:, 1], course, speed, length, beam)
            xy, head, us, ws = arcs(x, y, psi, u)
            cost = colregs_cost(xy, head, TIMES, (x, y, psi, u), targets,
                                Encounters(kind, role, start), cp)  # fmt: skip
            to_goal = np.arctan2(goal[1] - xy[:, -1, 1], goal[0] - xy[:, -1, 0])
            err = np.abs((head[:, -1] - to_goal + np.pi) % (2 * np.pi) - np.pi) / np.pi
            total = cost + 2.0 * err + 0.2 * (1 - us / SC.own_speed)
            i = int(np.argmin(total)) if np.isfinite(total).any() else int(np.argmax(
                np.where(np.isfinite(total), 0, 1)))  # fmt: skip
            u, w = us[i], ws[i]
        for k, v in zip(trace, (t, x, y, psi), strict=True):
            trace[k].append(v)
        x += u * STEP * math.cos(psi + 0.5 * w * STEP)
        y += u * STEP * math.sin(psi + 0.5 * w * STEP)
        psi += w * STEP
        t = round(t + STEP, 9)
    result = SimpleNamespace(trace={k: np.array(v) for k, v in trace.items()})
    return judge_run(result, tg, SC), t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default="1:23")
    args = ap.parse_args()
    lo, hi = (int(v) for v in args.cases.split(":"))
    ok = 0
    start = time.perf_counter()
    print("| case | time [s] | least distance [m] | intrusion [m] | verdicts |")
    print("|---:|---:|---:|---:|---|")
    for case in range(lo, hi):
        verdicts, t_end = run(case)
        ok += all(v.compliant for v in verdicts)
        text = "; ".join(
            f"{v.target} {v.rule} {v.course_change_deg:+.0f} deg: "
            f"{'ok' if v.compliant else ', '.join(v.reasons)}"
            for v in verdicts
        )
        print(f"| {case} | {t_end:.0f} | {min(v.min_distance for v in verdicts):.1f} "
              f"| {max(v.domain_intrusion for v in verdicts):.1f} | {text} |")  # fmt: skip
    print(f"\n{ok} of {hi - lo} cases compliant for every target "
          f"({time.perf_counter() - start:.0f} s wall)")  # fmt: skip


if __name__ == "__main__":
    main()
