"""``python -m doorbench``: the same as the ``doorbench`` command."""

import sys

from doorbench.cli import main

sys.exit(main())
