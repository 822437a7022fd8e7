"""The errors catapult_opt raises for input it cannot use, all in one place.

Each carries a message that names the file, key, column or argument at
fault and what was expected; the command line prints it and exits with 2.
"""

from __future__ import annotations

from .limits import EXCERPT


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


def excerpt(value, limit: int = EXCERPT) -> str:
    """``repr(value)`` cut to about ``limit`` characters, never building the whole repr.

    A bad value is quoted back in a message; a 10 MB list, or a structure of
    shared aliases whose repr would be exponentially long, is quoted by its
    first few items only.
    """
    out: list[str] = []
    room = [limit]

    def put(text: str) -> bool:
        if room[0] <= 0:
            return False
        out.append(text[:room[0]])
        room[0] -= len(text)
        return room[0] > 0

    def walk(v, depth: int, active: set) -> bool:
        if isinstance(v, (list, tuple, dict, set, frozenset)):
            if id(v) in active or depth > 8:
                return put("...")
            brackets = "[]" if isinstance(v, list) else "()" if isinstance(v, tuple) else "{}"
            if not put(brackets[0]):
                return False
            items = v.items() if isinstance(v, dict) else v
            for i, item in enumerate(items):
                if i and not put(", "):
                    return False
                if isinstance(v, dict):
                    key, val = item
                    if not (walk(key, depth + 1, active | {id(v)}) and put(": ")):
                        return False
                    item = val
                if not walk(item, depth + 1, active | {id(v)}):
                    return False
            return put(brackets[1])
        if isinstance(v, str):
            return put(repr(v[:limit + 1]) if len(v) <= limit else repr(v[:limit]) + "...")
        if isinstance(v, int) and not isinstance(v, bool) and v.bit_length() > 4 * limit:
            digits = len(str(abs(v))) if v.bit_length() < 13000 else None  # < 4300 digits
            return put(f"<an integer of {digits} digits>" if digits else "<a huge integer>")
        return put(repr(v))

    complete = walk(value, 0, set())
    text = "".join(out)
    return text if complete else text[:limit] + "..."


class OutputError(Exception):
    """An output file that cannot be written; the message names the path."""

    def __init__(self, path, reason: str):
        self.path, self.reason = str(path), reason
        super().__init__(f"{path}: {reason}")
