"""``python -m validation``: the ``validate`` command."""

import sys

from validation.cli import main

sys.exit(main())
