"""Cost of the COLREGs critic per control step, on Imazu cases, with the real DWA.

Runs each case with ``colregs`` on (after one warm-up run) and times the critic's
``prepare`` + ``score`` inside the run, and the whole run with the critic on and off
(one process, interleaved, medians of ``--repeat`` runs):

    python benchmarks/colregs_critic_cost.py --cases 1 14 --repeat 3
"""

from __future__ import annotations

import argparse
import statistics
import time

import usvplan
from usvplan.control.critics_colregs import ColregsCritic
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, nargs="+", default=[1, 14])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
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
