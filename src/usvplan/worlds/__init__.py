"""Generated benchmark worlds: cluttered post fields and arenas of moving discs.

``usvplan worlds clutter|dynamic --count N --seed S --out DIR`` writes them
(:mod:`usvplan.worlds.io`); see ``docs/worlds.md``.
"""
