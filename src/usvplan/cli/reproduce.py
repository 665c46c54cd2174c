"""``usvplan reproduce [global|dynamic|imazu] --out DIR``: the paper's experiments (and Imazu).

Reproduce the paper's experiments: Tables 1, 3, 4 and Figs. 2, 5, 8, 12, 13 (global), Figs.
14-15 (dynamic); the 22 Imazu encounters with COLREGs on/off (imazu). With no experiment
named, runs the paper's (global and dynamic); all adds imazu. The files are written as a
set: all of them replace their namesakes under --out (other files stay), or, if one fails,
none is written.
"""

from __future__ import annotations

import argparse
import importlib
from pathlib import Path

__all__ = ["HELP", "add_arguments", "run"]

# experiment name -> module with run(out: Path, *, quick: bool, progress: bool) -> list[Path]
EXPERIMENTS = {
    "global": "usvplan.experiments.paper_global",
    "dynamic": "usvplan.experiments.paper_dynamic",
    "imazu": "usvplan.experiments.imazu",
}
# what `usvplan reproduce` runs when no experiment is named: the paper's own (about a
# minute); `all` adds the 22 Imazu encounters (about five minutes more)
PAPER = ("global", "dynamic")


HELP = "reproduce the paper's tables and figures"


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The arguments of ``usvplan reproduce``."""
    p.add_argument("experiment", nargs="?", choices=[*EXPERIMENTS, "paper", "all"], default="paper")
    p.add_argument("--out", type=Path, default=Path("results"), help="output folder")
    p.add_argument(
        "--quick", action="store_true", help="fewer timing repetitions (for smoke tests)"
    )
    p.add_argument("--quiet", "--no-progress", dest="quiet", action="store_true",
                   help="no progress bars (off anyway when stderr is not a terminal)")  # fmt: skip
    p.add_argument(
        "--scale", choices=("usv", "coastal", "ship"), default="usv",
        help="imazu: the ships' sizes and speeds (default usv: 4 m at 2 m/s)",
    )  # fmt: skip


def run(args: argparse.Namespace) -> int:
    """Run the chosen experiments and list the files written."""
    import sys

    from usvplan._atomic import output_folder

    groups = {"paper": list(PAPER), "all": list(EXPERIMENTS)}
    names = groups.get(args.experiment, [args.experiment])
    written = []
    # every file is written into a temporary folder beside --out and moves in only when
    # all experiments are done (an unusable --out fails now, not after minutes of work)
    with output_folder(args.out) as staging:
        for name in names:
            module = importlib.import_module(EXPERIMENTS[name])
            out = staging / name
            progress = not args.quiet and sys.stderr.isatty()
            extra = {"scale": args.scale} if name == "imazu" else {}
            files = module.run(out, quick=args.quick, progress=progress, **extra)
            written += [args.out / path.relative_to(staging) for path in files]
    for path in written:
        print(path)
    return 0
