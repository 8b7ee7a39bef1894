"""Run ``rtedit.cli.main`` on each argument list of a JSON file (a list of lists); exit 1 at the first failure."""

import json
import sys

from rtedit.cli import main

if __name__ == "__main__":
    for argv in json.loads(open(sys.argv[1]).read()):
        if main(argv) != 0:
            sys.exit(f"rtedit {' '.join(argv)} failed")
