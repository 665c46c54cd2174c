"""Readers and writers of the map formats usvplan understands.

One module per format; :mod:`usvplan.maps.io` dispatches to them by file extension
through its format table (which reads the shared checks of origin and resolution from
here). See ``docs/formats.md`` for every convention.
"""

from usvplan.maps.formats._common import check_origin, check_resolution

__all__ = ["check_origin", "check_resolution"]
