"""Errors with a meaning for the command line: a refused case (exit 2), a stopped run (exit 1)."""


class CaseError(ValueError):
    """The case cannot be run as written; the message names the field and the rule."""


class RunStopped(RuntimeError):
    """The run could not continue; the message says why. Results written so far stay valid."""
