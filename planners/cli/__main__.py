"""``python -m planners.cli``: the ``redarm`` command line."""

import sys

from planners.cli import main

if __name__ == "__main__":  # worker processes (forkserver) re-import this module
    sys.exit(main())
