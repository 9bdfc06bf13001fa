"""``python -m bikecore.cli``: the command line, as ``python -m bikecore``."""

import sys

from bikecore.cli import main

sys.exit(main())
