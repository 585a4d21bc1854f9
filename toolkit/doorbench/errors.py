"""One exception type for bad input: the message names the file, the record, what was expected."""


class DoorbenchError(Exception):
    """A user-facing error; the CLI prints its message (no traceback) and exits with status 2."""
