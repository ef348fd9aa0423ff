"""``python -m reduced``."""

import sys

from reduced.cli import main

sys.exit(main())
