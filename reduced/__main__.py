"""``python -m reduced``."""

import sys

from reduced.cli.summary import main

sys.exit(main())
