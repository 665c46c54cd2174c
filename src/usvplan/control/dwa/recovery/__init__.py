"""When the DWA's normal choice fails, in the order it tries them.

- :mod:`~usvplan.control.dwa.recovery.fallbacks`: no admissible sample in the window
  (relaxed margins, the evading turn, the last resort);
- :mod:`~usvplan.control.dwa.recovery.escapes`: escape manoeuvres planned ahead when a
  mover closes in (turn away, stop and wait, reverse);
- :mod:`~usvplan.control.dwa.recovery.backoff`: backing off when the vessel is stuck.
"""
