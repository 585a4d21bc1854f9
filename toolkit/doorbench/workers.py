"""Worker processes leave Ctrl-C to their parent: the parent stops the pool and says so in
one line, instead of every worker printing its own traceback."""

from __future__ import annotations

import signal


def leave_interrupts_to_parent() -> None:
    """Call first in a worker process (a pool's initializer)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
