"""``python -m cracklib``: the command line (:mod:`cracklib.pipeline.cli`)."""

import sys

from cracklib.pipeline.cli import main

if __name__ == "__main__":
    sys.exit(main())
