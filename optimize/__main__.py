"""``python -m optimize``: the ``optimal-gait`` command."""

from optimize.cli import main

raise SystemExit(main())
