"""Entry point of the ``usvplan`` command.

Each sub-command lives in its own module, listed in :data:`COMMANDS` and named as
the command: its ``HELP`` line, ``add_arguments(parser)`` and ``run(args)`` (the exit
status); its module docstring, after the first line, is the command's ``--help``
description. This module alone makes the parsers, wires them and turns every input
error into one line on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
from collections.abc import Sequence
from types import ModuleType

from usvplan import __version__
from usvplan.cli import _interrupt

__all__ = ["COMMANDS", "main"]

# One module per sub-command, in the order of `usvplan --help`.
COMMANDS: tuple[str, ...] = (
    "usvplan.cli.info",
    "usvplan.cli.convert",
    "usvplan.cli.plan",
    "usvplan.cli.bench",
    "usvplan.cli.coast",
    "usvplan.cli.chart",
    "usvplan.cli.ocean",
    "usvplan.cli.check",
    "usvplan.cli.traffic",
    "usvplan.cli.simulate",
    "usvplan.cli.view",
    "usvplan.cli.export_run",
    "usvplan.cli.montecarlo",
    "usvplan.cli.batch",
    "usvplan.cli.sweep",
    "usvplan.cli.report",
    "usvplan.cli.worlds",
    "usvplan.cli.reproduce",
)

EXIT_USAGE = 2

# import name of an optional dependency -> the extra of pyproject.toml that installs it
_GEO = ("gpxpy", "pymavlink", "pyogrio", "pyproj", "rasterio", "roaring_landmask", "searoute")
OPTIONAL_PACKAGES: dict[str, str] = {
    "global_land_mask": "coast",
    "shapely": "geo",
    "pyarrow": "results",
    "dask": "dask",
    "distributed": "dask",
    **dict.fromkeys(_GEO, "geo"),
    "foxglove": "view",
    "gymnasium": "gym",
}


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error message (no usage dump)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        _interrupt.close()  # the status is decided: a SIGINT must not add a second line
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(EXIT_USAGE)


def description(module: ModuleType) -> str:
    """A sub-command's ``--help`` text: its module docstring after the first line.

    One text serves the reader of the code and the user of the command.

    >>> import usvplan.cli.convert as convert
    >>> description(convert).split()[:4]
    ['Read', 'MAP', 'and', 'write']
    """
    return (module.__doc__ or "").partition("\n\n")[2].strip()  # module docstrings: no indent


def build_parser(modules: Sequence[str] = COMMANDS) -> argparse.ArgumentParser:
    """The argument parser with the sub-commands of ``modules`` (default: all of them)."""
    parser = _Parser(prog="usvplan", description="Path planning for unmanned surface vehicles.")
    parser.add_argument("--version", action="version", version=f"usvplan {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in modules:
        module = importlib.import_module(name)
        p = sub.add_parser(
            name.rpartition(".")[2].replace("_", "-"),  # export_run: `usvplan export-run`
            help=module.HELP,
            description=description(module),
            formatter_class=argparse.RawDescriptionHelpFormatter,  # keep the paragraphs
        )
        module.add_arguments(p)
        p.set_defaults(func=module.run)
    return parser


def needed_modules(argv: Sequence[str]) -> tuple[str, ...]:
    """The sub-command modules that parsing ``argv`` needs.

    Only the named command's (its ``register`` may import what its help text
    lists: maps, projections, coast sources), so ``usvplan plan`` does not pay
    for the others; every module for ``--help``, ``--version`` or a name that
    is not a command (whose error lists them all).

    >>> needed_modules(["plan", "map.txt", "--json"])
    ('usvplan.cli.plan',)
    >>> len(needed_modules(["--help"])) == len(COMMANDS)
    True
    """
    named = tuple(m for m in COMMANDS if argv and m.rpartition(".")[2].replace("_", "-") == argv[0])
    return named or COMMANDS


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; return the exit status (0 ok, 2 bad input, 1 no path/failed run,
    130 interrupted: then one line on stderr).

    A run from the command line (``argv`` None) always ends through
    :func:`usvplan.cli._interrupt.leave`, whatever the status (``--help`` and
    argparse's usage errors included): the process ends without the interpreter's
    clean-up, so a SIGINT after the status is decided can neither kill it nor add
    a traceback or a second line.
    """
    if argv is not None:
        return _run(list(argv))
    _interrupt.install()  # first of all: Ctrl-C while the command's modules load stops cleanly
    try:
        status = _run(sys.argv[1:])
    except SystemExit as exc:  # argparse: --help, --version, a usage error
        _interrupt.close()
        status = _exit_status(exc.code)
    except BaseException:  # a bug of ours: its traceback, then the same clean end
        _interrupt.close()
        traceback.print_exc()
        status = 1
    _interrupt.leave(status)
    return status  # not reached: leave ends the process


def _exit_status(code: object) -> int:
    """The status ``SystemExit(code)`` ends Python with (a message: printed, status 1)."""
    if code is None or isinstance(code, int):
        return int(code or 0)
    sys.stderr.write(f"{code}\n")
    return 1


def _run(argv: list[str]) -> int:
    try:
        status = _dispatch(argv)
    except KeyboardInterrupt:
        _interrupt.close()
        status = None
    interrupted = _interrupt.seen()
    if status is None or (interrupted and status != _interrupt.EXIT_INTERRUPTED):
        _fail("interrupted")  # a command that stops on its own returns 130 after its line
        status = _interrupt.EXIT_INTERRUPTED
    return status


def _dispatch(argv: list[str]) -> int:
    parser = build_parser(needed_modules(argv))
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        _interrupt.close()
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    _interrupt.running()
    # every way out closes first (the status is decided: a SIGINT from then on is
    # ignored), then writes its line
    try:
        status = args.func(args)
    except BrokenPipeError:
        # The reader went away (`usvplan info MAP | head`): not an error of ours.
        _interrupt.close()
        _silence_stdout()
        return 0
    except ModuleNotFoundError as exc:  # an optional dependency of this command is missing
        extra = OPTIONAL_PACKAGES.get((exc.name or "").partition(".")[0])
        if extra is None:
            raise
        _interrupt.close()
        _fail(f"this command needs {exc.name}, not installed: pip install 'usvplan[{extra}]'")
        return EXIT_USAGE
    except ValueError as exc:  # every usvplan input error is a ValueError
        _interrupt.close()
        _fail(str(exc))
        return EXIT_USAGE
    except OSError as exc:
        _interrupt.close()
        name = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        _fail(f"{name}{exc.strerror or exc}")
        return EXIT_USAGE
    _interrupt.close()
    return int(status or 0)


def _silence_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush cannot fail again."""
    import os

    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())


def _fail(message: str) -> None:
    line = " ".join(message.split()) or "invalid input"
    if line == "interrupted":
        sys.stderr.write("usvplan: interrupted\n")
    elif not _interrupt.pending():  # an error caused by the interrupt: its line only
        sys.stderr.write(f"usvplan: error: {line}\n")


if __name__ == "__main__":
    raise SystemExit(main())
