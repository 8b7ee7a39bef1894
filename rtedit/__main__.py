import sys

from rtedit.cli import main

sys.exit(main())
