"""The ``rtedit`` command line: ``main(argv) -> int``.

Every failure is one line on stderr, ``rtedit: error: ...``; exit status 2
for usage errors and 1 for the others; never a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys

from rtedit.cli import commands
from rtedit.cli.usage import UsageError

PROG = "rtedit"


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)  # --components must not be read as --components-count
        super().__init__(*args, **kwargs)

    def error(self, message):  # one line, not usage + error
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description="Realtime editing of motion by its independent components.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for register in commands.REGISTRY:
        register(sub)
    for command in sub.choices.values():
        _add_units_option(command)
    return parser


def _add_units_option(p) -> None:
    """``--units`` on every command: the length unit of every input (BVH states none; it is guessed)."""
    p.add_argument("--units", metavar="UNIT", default=None,
                   help="length unit of the inputs: m, cm, mm, in, ft or a multiple ('5.64 cm'); "
                        "default: as the file states, a BVH's guessed from the body's height")


def _version() -> str:
    from rtedit import __version__
    return __version__


def _units(args):
    """The ``--units`` given (:func:`rtedit.io.stated_units`); a string that names no unit is a usage error."""
    from rtedit.errors import MotionError
    from rtedit.io import stated_units
    from rtedit.motion.units import check_units
    units = getattr(args, "units", None)
    try:
        return stated_units(None if units is None else check_units(units))
    except MotionError as e:
        raise UsageError(f"--units: {e}") from None


def main(argv: list[str] | None = None) -> int:
    from rtedit.errors import RteditError
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(sys.stderr)
            return 2
        with _units(args):
            return int(args.run(args) or 0)
    except UsageError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 2
    except RteditError as e:
        print(f"{PROG}: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{PROG}: error: interrupted", file=sys.stderr)
        return 1
    except MemoryError:
        print(f"{PROG}: error: out of memory", file=sys.stderr)
        return 1
    except BrokenPipeError:  # the reader of stdout left (| head): stop quietly, not at exit with a traceback
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as e:  # a file the system refused (exists, is a folder, no permission, disk full)
        where = f"{e.filename}: " if e.filename else ""
        print(f"{PROG}: error: {where}{e.strerror or e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
