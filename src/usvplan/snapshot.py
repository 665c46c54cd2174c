"""What a controller is told about the world at one instant (neutral: control and sim use it).

:mod:`usvplan.sim` builds snapshots from its moving obstacles; :mod:`usvplan.control`
reads them. Keeping the type here means neither package imports the other for it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["ObstacleSnapshot"]

_NO_XY = np.zeros((0, 2))
_NO_R = np.zeros(0)


@dataclasses.dataclass(frozen=True, eq=False)
class ObstacleSnapshot:
    """Arrays over the moving obstacles seen at one instant.

    ``positions`` (n, 2) [m], ``velocities`` (n, 2) [m/s], ``radii`` (n,) [m].
    Vessels (``kind: vessel`` obstacles) also have a hull: ``vessel`` (n,) bool,
    ``length`` and ``beam`` (n,) [m] (0 for a plain disc; ``None``: no vessels), which
    the COLREGs critic sizes the ship domain from (heading = direction of motion).
    ``t`` is the time [s] of the snapshot (the COLREGs critic's encounter clock).
    ``ids`` (n,) int: who each row is, kept from one snapshot to the next (a tracker's
    track numbers, which come and go); ``None``: the rows are the same movers in the
    same order for as long as their number stays the same.
    """

    positions: np.ndarray
    velocities: np.ndarray
    radii: np.ndarray
    vessel: np.ndarray | None = None
    length: np.ndarray | None = None
    beam: np.ndarray | None = None
    t: float = 0.0
    ids: np.ndarray | None = None

    @classmethod
    def empty(cls, t: float = 0.0) -> ObstacleSnapshot:
        """No obstacles, seen at time ``t`` [s]."""
        # the empty arrays are shared by every empty snapshot: they hold nothing to
        # change, and a run without movers asks for one every control period
        return cls(_NO_XY, _NO_XY, _NO_R, t=float(t))

    def __len__(self) -> int:
        return int(self.radii.shape[0])

    def predict(self, horizon: float, dt: float) -> np.ndarray:
        """Constant-velocity prediction: ``(K+1, n, 2)`` positions at ``k dt``, ``K dt = horizon``.

        >>> snap = ObstacleSnapshot(np.zeros((1, 2)), np.array([[1.0, 0.0]]), np.ones(1))
        >>> snap.predict(1.0, 0.5)[:, 0, 0].tolist()
        [0.0, 0.5, 1.0]
        """
        n = round(horizon / dt)
        k = dt * np.arange(n + 1)
        return self.positions[None, :, :] + k[:, None, None] * self.velocities[None, :, :]
