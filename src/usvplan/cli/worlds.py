"""``usvplan worlds clutter|dynamic|encounters --count N --seed S --out DIR``: generated worlds.

Write --count worlds (a map PNG and a scenario YAML each, with the difficulty in its meta:)
into --out. clutter: a 4.5 m field of 0.15 m posts (10-35 % fill, cellular-automaton
smoothing) that a 0.4 m-wide hull can cross, 10 m start to goal (--set passages: posts
off the lattice, and every route passes a gap of 0.40-0.42 m). dynamic: a walled 22 m
arena with 5-25 looping discs of 0.5 m at 0.5-2 m/s, 20 m start to goal. encounters: random
head-on, crossing and overtaking situations with one vessel each, within the rules'
definitions (--colregs turns the COLREGs critic on; --scale usv|coastal|ship picks the ships'
sizes and speeds: a 4 m USV at 2 m/s, 30 m at 10 kn, 150 m at 15 kn). The same --seed
gives the same worlds.
Run them with `usvplan batch DIR --out results.csv`.
"""

from __future__ import annotations

import argparse
from pathlib import Path

__all__ = ["HELP", "add_arguments", "run"]


HELP = "generate benchmark worlds (post clutter, arenas of moving discs)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan worlds``."""
    p.add_argument("kind", choices=("clutter", "dynamic", "encounters"), help="kind of world")
    p.add_argument("--count", type=int, default=10, help="number of worlds (default 10)")
    p.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    p.add_argument("--out", type=Path, required=True, help="output folder")
    p.add_argument(
        "--colregs", action="store_true", help="encounters: scenarios with colregs: true"
    )
    p.add_argument(
        "--set", dest="variant", choices=("standard", "passages"), default="standard",
        help="clutter: standard, or passages (posts off the lattice; every route passes a "
        "0.40-0.42 m gap)",
    )  # fmt: skip
    p.add_argument("--quiet", action="store_true", help="no progress bar (off when not a tty)")
    p.add_argument(
        "--scale", choices=("usv", "coastal", "ship"), default="usv",
        help="encounters: the ships' sizes and speeds (default usv)",
    )  # fmt: skip


def run(args: argparse.Namespace) -> int:
    """Generate and write the worlds; print how many and where."""
    from usvplan.errors import ParameterError

    if not 1 <= args.count <= 100_000:
        raise ParameterError(f"--count: must be an integer in [1, 100000], got {args.count}")
    if args.seed < 0:
        raise ParameterError(f"--seed: must be an integer >= 0, got {args.seed}")
    if args.kind == "encounters" and args.variant != "standard":
        raise ParameterError(f"--set: encounters have no set {args.variant!r} (only standard)")
    if args.kind == "encounters":  # vessels and COLREGs: usvplan.colregs's own generator
        from usvplan.colregs.encounters import write_vessel_worlds

        written = write_vessel_worlds(
            args.count, args.seed, args.out, colregs=args.colregs, scale=args.scale,
            progress=not args.quiet,
        )  # fmt: skip
    else:
        from usvplan.worlds.io import write_worlds

        written = write_worlds(
            args.kind, args.count, args.seed, args.out, not args.quiet, args.variant
        )
    print(f"{len(written)} {args.kind} worlds in {args.out}")
    return 0
