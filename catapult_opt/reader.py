"""Reading problem files: bytes, text and YAML, each step guarded.

The data files a problem names (launch records, cord tables) are read by the
same two first steps, `read_text`.

A problem file is read as bytes (at most `limits.MAX_FILE_BYTES`), decoded as
UTF-8 (or as UTF-8, UTF-16 or UTF-32 when it starts with a byte-order mark),
and parsed by a YAML loader that refuses what a problem file never needs and
what would take the loader or the validation unbounded time or memory:
nesting deeper than `limits.MAX_DEPTH`, aliases that expand to more than
`limits.MAX_NODES` values (a "billion laughs" file), a recursive alias, an
integer of more than `limits.MAX_INTEGER_DIGITS` digits, and a key given
twice in one mapping (YAML would keep the last one silently).  Every refusal
is a `ProblemError` naming the file, the line and the column.
"""

from __future__ import annotations

import codecs
import os
import stat
from pathlib import Path

import yaml

from .errors import ProblemError
from .limits import MAX_DEPTH, MAX_FILE_BYTES, MAX_INTEGER_DIGITS, MAX_NODES

_BOMS = (  # longest first: the UTF-32 LE mark begins with the UTF-16 LE one
    (codecs.BOM_UTF32_LE, "utf-32-le", "UTF-32"), (codecs.BOM_UTF32_BE, "utf-32-be", "UTF-32"),
    (codecs.BOM_UTF8, "utf-8", "UTF-8"),
    (codecs.BOM_UTF16_LE, "utf-16-le", "UTF-16"), (codecs.BOM_UTF16_BE, "utf-16-be", "UTF-16"),
)


def read_bytes(path: str | Path, limit: int = MAX_FILE_BYTES, what: str = "file",
               error: type[Exception] = ProblemError) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes; ``error`` otherwise.

    ``error`` is raised as ``error(source, [messages])``: `ProblemError` for a
    problem file, `DataError` for a data file (a launch record, a cord table).
    """
    path = Path(path)
    try:
        # without blocking: opening a pipe to read would wait for a writer
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with open(fd, "rb") as f:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise error(str(path), [f"not a regular file; expected a {what}"])
            data = f.read(limit + 1)
    except OSError as err:
        raise error(str(path), [f"cannot read the file: {err.strerror}"]) from None
    if len(data) > limit:
        raise error(str(path), [f"larger than {limit:,} bytes, the most a {what} may "
                                "hold (see the limits in docs/limits.md)"])
    return data


def decode(data: bytes, source: str, text: str = "YAML text",
           error: type[Exception] = ProblemError) -> str:
    """Text of a file's bytes: UTF-8, or what its byte-order mark names (``text``: what the
    file should hold, for the message; ``error`` as in `read_bytes`)."""
    for bom, codec, name in _BOMS:
        if data.startswith(bom):
            try:
                return data[len(bom):].decode(codec)
            except UnicodeDecodeError as err:
                raise error(source, [f"starts with a {name} byte-order mark but "
                                     f"byte {err.start + len(bom)} is not {name}"]) from None
    if b"\x00" in data:
        zeros = data[1::2].count(0) + data[::2].count(0)
        hint = (" (it looks like UTF-16 without a byte-order mark)"
                if zeros >= len(data) // 2 - 1 and len(data) > 1 else "")
        raise error(source, [f"holds NUL bytes, so it is not a text file{hint}; "
                             f"expected {text} in UTF-8"])
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        column = err.start - (data.rfind(b"\n", 0, err.start) + 1) + 1
        byte = data[err.start]
        guess = ""
        try:
            data.decode("cp1252")
            guess = "; it may be Latin-1 or Windows-1252 text"
        except UnicodeDecodeError:
            pass
        raise error(source, [f"line {line}, column {column}: byte 0x{byte:02x} is not "
                             f"UTF-8{guess}; save the file as UTF-8"]) from None


def read_text(path: str | Path, what: str, text: str, error: type[Exception] = ProblemError,
              limit: int = MAX_FILE_BYTES) -> str:
    """The text of a regular file of at most ``limit`` bytes, decoded as `decode` does."""
    return decode(read_bytes(path, limit, what, error), str(path), text, error)


def _where(mark) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""


class _RefusedError(Exception):
    """What the guarded loader refuses, with the place in the file."""

    def __init__(self, mark, message: str):
        super().__init__(_where(mark) + message)


_BASE = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's parser when it is there


class GuardedLoader(_BASE):
    """PyYAML's safe loader, refusing integers of too many digits."""

    def construct_yaml_int(self, node):
        digits = sum(c.isdigit() for c in str(node.value))
        if digits > MAX_INTEGER_DIGITS:
            raise _RefusedError(node.start_mark, f"an integer of {digits} digits; a number "
                                f"in a problem file has at most {MAX_INTEGER_DIGITS}")
        return super().construct_yaml_int(node)


GuardedLoader.add_constructor("tag:yaml.org,2002:int", GuardedLoader.construct_yaml_int)


class _Collection:
    """An open mapping or list while the parser's events come: its keys and its size."""

    def __init__(self, mapping: bool, anchor: str | None):
        self.mapping, self.anchor = mapping, anchor
        self.size = 1                     # values inside, itself included, aliases expanded
        self.seen: dict[str, int] = {}    # plain keys -> the line they are on
        self.key: str | None = None       # the key whose value comes next (or came last)
        self.want_key = True
        self.index = -1

    def where(self) -> str:
        if self.mapping:
            return "" if self.key is None else str(self.key)[:40]
        return f"[{self.index}]"

    def child_starts(self) -> None:
        """A key, a value or a list item begins."""
        if not self.mapping:
            self.index += 1

    def child_done(self) -> None:
        """A key, a value or a list item has ended."""
        if self.mapping:
            self.want_key = not self.want_key


def _path(stack: list[_Collection]) -> str:
    parts = [c.where() for c in stack if c.where()]
    return "".join(p if p.startswith("[") or i == 0 else "." + p for i, p in enumerate(parts))


def _check_events(text: str) -> None:
    """Nesting, duplicate keys and the size with every alias expanded, from the events.

    The count runs as the events come, so an alias bomb is refused as soon as
    its expansion passes `limits.MAX_NODES`, before anything is built.
    """
    sizes: dict[str, int] = {}   # anchor -> values it stands for, expanded
    stack: list[_Collection] = []
    total = 0
    for event in yaml.parse(text, Loader=_BASE):
        top = stack[-1] if stack else None
        if isinstance(event, yaml.CollectionStartEvent):
            if len(stack) >= MAX_DEPTH:
                raise _RefusedError(event.start_mark, f"nested deeper than {MAX_DEPTH} "
                                    "levels; a problem file needs a few")
            if top is not None:
                top.child_starts()
                if top.mapping and top.want_key:
                    top.key = None  # a key that is itself a collection: nothing to compare
            stack.append(_Collection(isinstance(event, yaml.MappingStartEvent), event.anchor))
            total += 1
        elif isinstance(event, yaml.CollectionEndEvent):
            done = stack.pop()
            if done.anchor is not None:
                sizes[done.anchor] = done.size
            if stack:
                stack[-1].size += done.size
                stack[-1].child_done()
            continue
        elif isinstance(event, (yaml.ScalarEvent, yaml.AliasEvent)):
            if isinstance(event, yaml.AliasEvent):
                if event.anchor not in sizes:
                    inside = any(c.anchor == event.anchor for c in stack)
                    raise _RefusedError(event.start_mark, f"the alias *{event.anchor} "
                                        + ("refers to the collection it is inside (a "
                                           "recursive alias)" if inside else "names no anchor "
                                           "before it"))
                count = sizes[event.anchor]
            else:
                count = 1
                if event.anchor is not None:
                    sizes[event.anchor] = 1
            if top is not None:
                top.child_starts()
            if top is not None and top.mapping and top.want_key:
                key = event.value if isinstance(event, yaml.ScalarEvent) else None
                if key is not None and key != "<<":  # '<<' merges keys these may override
                    if key in top.seen:
                        top.key = key
                        raise _RefusedError(event.start_mark, f"{_path(stack)}: the key is "
                                            f"given twice in one mapping (first on line "
                                            f"{top.seen[key]}); YAML would keep the last "
                                            "silently")
                    top.seen[key] = event.start_mark.line + 1
                top.key = key
            total += count
            if top is not None:
                top.size += count
                top.child_done()
        else:
            continue
        if total > MAX_NODES:
            raise _RefusedError(event.start_mark, f"with its aliases expanded the file holds "
                                f"more than {MAX_NODES:,} values (an alias bomb?); a problem "
                                "file needs a few hundred")


def load_yaml(text: str, source: str):
    """The YAML document in ``text``, loaded by `GuardedLoader`; `ProblemError` naming
    ``source`` and the place for anything it refuses or cannot parse."""
    try:
        _check_events(text)
        return yaml.load(text, Loader=GuardedLoader)  # noqa: S506 - a safe loader
    except _RefusedError as err:
        raise ProblemError(source, [str(err)]) from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        what = getattr(err, "problem", None) or str(err)
        raise ProblemError(source, [f"{_where(mark)}YAML syntax error: {what}"]) from None
    except (ValueError, OverflowError, RecursionError) as err:  # a scalar the loader chokes on
        raise ProblemError(source, [f"a value YAML cannot read: {str(err)[:80]}"]) from None


def read_problem_document(path: str | Path):
    """The parsed YAML of a problem file, every step guarded (see the module notes)."""
    text = decode(read_bytes(path, what="problem file"), str(path))
    return load_yaml(text, str(path))
