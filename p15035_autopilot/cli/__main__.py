"""``python -m p15035_autopilot.cli``: the ``p15035`` command."""

import sys

from .main import main

sys.exit(main())
