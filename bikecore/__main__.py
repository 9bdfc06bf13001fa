"""``python -m bikecore``: the command line."""

import sys

from bikecore.cli import main

sys.exit(main())
