"""The command line's usage error: options that do not go together (exit 2, like argparse's own)."""


class UsageError(Exception):
    pass
