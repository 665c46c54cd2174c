"""Run the ``usvplan`` command in-process, as the CLI tests do."""

from usvplan.cli.main import main


def run(capsys, *argv):
    """``(exit status, stdout, stderr)`` of ``usvplan ARGV`` (argparse's exits included)."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse usage errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err
