"""``python -m reduced``."""

import sys

from reduced.cli.parser import main

sys.exit(main())
