"""``python -m doorbench``: the same as the ``doorbench`` command."""

from doorbench.cli import entry

entry()
