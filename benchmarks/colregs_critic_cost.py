"""Cost of the COLREGs critic per control step, on Imazu cases, with the real DWA.

Runs each case with ``colregs`` on (after one warm-up run) and times the critic's
``prepare`` + ``score`` inside the run, and the whole run with the critic on and off
(one process, interleaved, medians of ``--repeat`` runs):

    python benchmarks/colregs_critic_cost.py --cases 1 14 --repeat 3

``--baseline FILE`` also times another version of ``usvplan/colregs/cost.py`` (e.g. the
one before the far-target skip: ``git show 645cdd1:src/usvplan/colregs/cost.py >
/tmp/cost_before.py``) against the current one on the very calls of a run (recorded,
then replayed interleaved, medians of ``--repeat``), and checks both give equal costs.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import usvplan
from usvplan.control.dwa.critics import colregs as critics_colregs
from usvplan.control.dwa.critics.colregs import ColregsCritic
from usvplan.experiments.imazu import vessel_scenario


class _Timer:
    """Wraps ColregsCritic.prepare/score to add up their time and count the steps."""

    def __init__(self) -> None:
        self.seconds, self.steps = 0.0, 0
        self._prepare, self._score = ColregsCritic.prepare, ColregsCritic.score

    def __enter__(self) -> _Timer:
        timer = self

        def prepare(critic, ctx):
            start = time.perf_counter()
            timer._prepare(critic, ctx)
            timer.seconds += time.perf_counter() - start
            timer.steps += 1

        def score(critic, ctx, traj):
            start = time.perf_counter()
            out = timer._score(critic, ctx, traj)
            timer.seconds += time.perf_counter() - start
            return out

        ColregsCritic.prepare, ColregsCritic.score = prepare, score
        return self

    def __exit__(self, *exc: object) -> None:
        ColregsCritic.prepare, ColregsCritic.score = self._prepare, self._score


def recorded_calls(case: int) -> list[tuple]:
    """The arguments of every ``colregs_cost`` call of the critic in one run of ``case``."""
    calls, cost = [], critics_colregs.colregs_cost

    def record(*args):
        calls.append(args)
        return cost(*args)

    critics_colregs.colregs_cost = record
    try:
        usvplan.simulate(vessel_scenario(case, True))
    finally:
        critics_colregs.colregs_cost = cost
    return calls


def against_baseline(path: Path, cases: list[int], repeat: int) -> None:
    """Median time per call of the baseline cost and the current one, interleaved."""
    spec = importlib.util.spec_from_file_location("cost_baseline", path)
    baseline = importlib.util.module_from_spec(spec)
    sys.modules["cost_baseline"] = baseline  # its dataclasses look their module up
    spec.loader.exec_module(baseline)
    print("| case | calls | baseline per step [ms] | current per step [ms] | ratio |")
    print("|---:|---:|---:|---:|---:|")
    for case in cases:
        calls = recorded_calls(case)
        times = {"baseline": [], "current": []}
        for _ in range(repeat):
            for name, fn in (("baseline", baseline.colregs_cost),
                             ("current", critics_colregs.colregs_cost)):  # fmt: skip
                start = time.perf_counter()
                outs = [fn(*args) for args in calls]
                times[name].append((time.perf_counter() - start) / len(calls))
                if name == "baseline":
                    ref = outs
                else:
                    for a, b in zip(ref, outs, strict=True):
                        np.testing.assert_array_equal(a, b)
        old, new = (statistics.median(times[k]) for k in ("baseline", "current"))
        print(f"| {case} | {len(calls)} | {1e3 * old:.2f} | {1e3 * new:.2f} | {old / new:.1f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, nargs="+", default=[1, 14])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--baseline", type=Path, default=None, help="a cost.py to time against")
    args = ap.parse_args()
    if args.baseline is not None:
        against_baseline(args.baseline, args.cases, args.repeat)
        return
    usvplan.simulate(vessel_scenario(1, True))  # warm-up (imports, numba caches)
    print("| case | vessels | steps | critic per step [ms] | run on [s] | run off [s] |")
    print("|---:|---:|---:|---:|---:|---:|")
    for case in args.cases:
        critic, on, off, steps = [], [], [], 0  # runs [s]
        for _ in range(args.repeat):
            with _Timer() as timer:
                start = time.perf_counter()
                usvplan.simulate(vessel_scenario(case, True))
                on.append(time.perf_counter() - start)
            critic.append(timer.seconds / timer.steps)
            steps = timer.steps
            start = time.perf_counter()
            usvplan.simulate(vessel_scenario(case, False))
            off.append(time.perf_counter() - start)
        n = len(vessel_scenario(case, False)["obstacles"])
        print(f"| {case} | {n} | {steps} | {1e3 * statistics.median(critic):.2f} "
              f"| {statistics.median(on):.1f} | {statistics.median(off):.1f} |")  # fmt: skip


if __name__ == "__main__":
    main()
