"""``python -m planners.cli``: the ``redarm`` command line."""

import sys

from planners.cli import main

sys.exit(main())
