"""``usvplan.simulate``: run a scenario (YAML path, dict or :class:`Scenario`)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

from usvplan.params import from_mapping
from usvplan.sim.scenario import Scenario, SimSettings, load_scenario
from usvplan.sim.simulator import SimResult, run

__all__ = ["simulate"]


def simulate(
    scenario: Scenario | Mapping[str, Any] | str | os.PathLike[str], seed: int | None = None
) -> SimResult:
    """Simulate a scenario in closed loop (global plan + DWA + USV model).

    Parameters
    ----------
    scenario : Scenario, mapping or path
        A validated :class:`~usvplan.sim.scenario.Scenario`, the same structure as a
        dict (see :mod:`usvplan.sim.scenario`), or the path of a YAML file.
    seed : int, optional
        Overrides the scenario's ``seed``.

    Returns
    -------
    SimResult
        ``trace`` (dict of arrays per column, see
        :data:`~usvplan.sim.simulator.TRACE_COLUMNS`), ``events``, ``path`` (the
        global path [m]), ``outcome`` and :meth:`~SimResult.summary`.

    Raises
    ------
    ScenarioError, ParameterError
        Invalid scenario or ``seed``; the message names the key.

    Examples
    --------
    >>> import usvplan
    >>> res = usvplan.simulate({
    ...     "map": {"rows": ["......", "......", "......"]},
    ...     "start": [0.5, 1.5, 0], "goal": [5.5, 1.5], "planner": "astar",
    ...     "vehicle": {"v_max": 0.5}, "time_limit": 60, "control_dt": 0.2})
    >>> res.outcome, res.summary()["collision"]
    ('reached', False)
    """
    if seed is not None:  # the scenario's own rule: an int in [0, 2^63)
        seed = from_mapping(SimSettings, {"seed": seed}).seed
    return run(load_scenario(scenario), seed=seed)
