"""The errors catapult_opt raises for input it cannot use, all in one place.

Each carries a message that names the file, key, column or argument at
fault and what was expected; the command line prints it and exits with 2.
"""

from __future__ import annotations


class ProblemError(Exception):
    """A problem file that cannot be used; ``errors`` lists each fault."""

    def __init__(self, source: str, errors: list[str]):
        self.source, self.errors = source, errors
        super().__init__(f"{source}: " + ("\n  " if len(errors) > 1 else "")
                         + "\n  ".join(errors))


class GridError(ValueError):
    """A sweep axis that cannot be used; the message names the key."""


class SweepError(ValueError):
    """A sweep that cannot run as asked (its CSV belongs to another sweep, ...)."""


class ClusterError(RuntimeError):
    """The cluster a sweep runs on failed: its scheduler went away, or a task failed there."""


class UsageError(Exception):
    """Bad command-line input."""


class DataError(ValueError):
    """A data file (a cord table, a launch record) that cannot be used.

    ``errors`` lists each fault, each naming the line and column at fault.
    """

    def __init__(self, source: str, errors: list[str]):
        self.source, self.errors = source, errors
        super().__init__(f"{source}: " + ("\n  " if len(errors) > 1 else "")
                         + "\n  ".join(errors))
