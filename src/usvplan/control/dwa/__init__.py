"""The dynamic window approach (paper Section 3.2, Eq. 16-22), built from parts.

- :mod:`~usvplan.control.dwa.controller`: :class:`DWA`, one control step from the parts;
- :mod:`~usvplan.control.dwa.params`: :class:`DWAParams`, its frozen parameters;
- :mod:`~usvplan.control.dwa.sampler` and :mod:`~usvplan.control.dwa.generator`: the
  dynamic window's velocity samples and their rolled-out trajectories;
- :mod:`~usvplan.control.dwa.critics`: the ``CRITICS`` registry that scores them;
- :mod:`~usvplan.control.dwa.recovery`: what happens when no sample is admissible
  (fallbacks, escape manoeuvres, backing off);
- ``_kernels``: the numba kernels the parts share (rollouts, motion, escapes).
"""

from usvplan.control.dwa.controller import DWA
from usvplan.control.dwa.params import DWAParams

__all__ = ["DWA", "DWAParams"]
