"""``python -m rollover_ros``: the ``rollover`` command line."""

import sys

from rollover_ros.cli import main

sys.exit(main())
