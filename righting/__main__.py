"""``python -m righting``: the ``righting`` command line."""

import sys

from righting.cli import main

sys.exit(main())
