"""Sensor models: what the vessel can measure of the moving obstacles (docs/sensing.md).

A scenario chooses one with ``sensing: {type: NAME, ...}`` (default ``perfect``):
:data:`SENSORS` builds it by name with its frozen ``Params``. A sensor turns the
truth at one instant (:class:`~usvplan.sensing.base.Truth`) into a
:class:`~usvplan.sensing.base.Report`; :mod:`usvplan.tracking` turns the reports
into the tracks the controller sees.

>>> SENSORS.names()
['ais', 'detections', 'perfect']
>>> SENSORS.make({"type": "detections", "sigma": 0.2}).params.sigma
0.2
"""

from usvplan.registry import Registry
from usvplan.sensing.base import Report, Sensor, Truth

__all__ = ["SENSORS", "Report", "Sensor", "Truth"]

SENSORS = Registry(
    "sensor",
    {
        "perfect": "usvplan.sensing.models:Perfect",
        "detections": "usvplan.sensing.models:Detections",
        "ais": "usvplan.sensing.models:AIS",
    },
)
"""Sensor models by name (``sensing.type`` of a scenario)."""
