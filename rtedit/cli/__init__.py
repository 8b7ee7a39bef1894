"""The ``rtedit`` command line: ``main(argv) -> int``.

Every failure is one line on stderr, ``rtedit: error: ...``; exit status 2
for usage errors and 1 for the others; never a traceback.
"""

from __future__ import annotations

import argparse
import sys

from rtedit.cli import commands
from rtedit.cli.usage import UsageError

PROG = "rtedit"


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, not usage + error
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description="Realtime editing of motion by its independent components.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for register in commands.REGISTRY:
        register(sub)
    return parser


def _version() -> str:
    from rtedit import __version__
    return __version__


def main(argv: list[str] | None = None) -> int:
    from rtedit.errors import RteditError
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(sys.stderr)
            return 2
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


if __name__ == "__main__":
    sys.exit(main())
