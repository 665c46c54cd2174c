"""Replays of runs: a self-contained HTML viewer (:mod:`usvplan.view.html`), MCAP export
(:mod:`usvplan.view.mcap`), and the run folder read back (:mod:`usvplan.view.rundata`)."""
