"""numba kernels of the DWA's parts: trajectory roll-out and scoring (``rollout``), exact
arcs and map distances (``motion``), escape margins (``escape``), and the namedtuples of
arrays they take (``structs``). Private to :mod:`usvplan.control.dwa`."""
