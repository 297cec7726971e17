"""``python -m tools.probe``: see :mod:`tools.probe`."""

import sys

from .runner import main

sys.exit(main())
