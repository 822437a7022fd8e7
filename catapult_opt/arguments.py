"""Arguments of the Python API: numpy and pandas values made plain, every argument checked.

Numbers and lists reach the API as numpy scalars and arrays (0-d ones too),
ranges, pandas Series and Index, xarray DataArrays: `plain` turns them into
the Python numbers and lists a problem file holds.  The checks below raise
`TypeError` for an argument of the wrong type and `ValueError` for a wrong
value, each naming the parameter, the value and what was expected.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np


def plain(value):
    """``value`` with numpy, pandas and xarray numbers and arrays as Python numbers and lists.

    Mappings and lists are converted item by item; anything else is returned
    as it is (for the checks that follow to judge).
    """
    if isinstance(value, np.generic):
        return value.item()
    if value is None or type(value) in (bool, int, float, str):
        return value
    if isinstance(value, np.ndarray):
        return plain(value.item()) if value.ndim == 0 else [plain(v) for v in value]
    if isinstance(value, range):
        return list(value)
    if isinstance(value, Mapping):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, (int, float)):  # a subclass of int or float
        return float(value) if isinstance(value, float) else int(value)
    to_numpy = getattr(value, "to_numpy", None)  # pandas Series/Index, xarray DataArray
    if callable(to_numpy) and hasattr(value, "dtype"):
        return plain(np.asarray(to_numpy()))
    return value


def describe(value) -> str:
    """A short description of a value for a message: its type and a clipped repr."""
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{type(value).__name__} {text}"


def problem_arg(value, name: str = "problem"):
    """A `Problem` from a Problem, a path to a problem file or a shipped problem's name."""
    from .problem import Problem, load_problem

    if isinstance(value, Problem):
        return value
    if isinstance(value, (str, os.PathLike)):
        return load_problem(value)
    raise TypeError(f"{name}: expected a Problem, a path to a problem file or the name of a "
                    f"shipped problem (such as 'paper_example'), got {describe(value)}")


def integer_arg(value, name: str, low: int | None = None, high: int | None = None) -> int:
    """An integer (numpy's too) in ``[low, high]``; bools and fractions refused."""
    value = plain(value)
    span = (f"in [{low}, {high}]" if low is not None and high is not None
            else f">= {low}" if low is not None else "")
    expected = f"an integer {span}".rstrip()
    if isinstance(value, float) and math.isfinite(value) and not value.is_integer():
        raise ValueError(f"{name} = {value!r}: expected {expected} (a whole number)")
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{name}: expected {expected}, got {describe(value)}")
    if (low is not None and value < low) or (high is not None and value > high):
        raise ValueError(f"{name} = {value!r}: expected {expected}")
    return value


def flag_arg(value, name: str) -> bool:
    """True or False (numpy's bool too)."""
    value = plain(value)
    if not isinstance(value, bool):
        raise TypeError(f"{name}: expected True or False, got {describe(value)}")
    return value


def optional_flag_arg(value, name: str) -> bool | None:
    """True, False or None."""
    return None if value is None else flag_arg(value, name)


def path_arg(value, name: str) -> Path | None:
    """None, or a file path (str or os.PathLike, not empty)."""
    if value is None:
        return None
    if not isinstance(value, (str, os.PathLike)):
        raise TypeError(f"{name}: expected a file path (str or os.PathLike), got "
                        f"{describe(value)}")
    if not os.fspath(value).strip():
        raise ValueError(f"{name} = {value!r}: expected a file path, got an empty string")
    return Path(value)


def choice_arg(value, name: str, options) -> str | None:
    """None, or one of ``options``."""
    if value is None:
        return None
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected one of {', '.join(map(repr, options))}, got "
                        f"{describe(value)}")
    if value not in options:
        raise ValueError(f"{name} = {value!r}: expected one of {', '.join(map(repr, options))}")
    return value


def instance_arg(value, name: str, cls: type, what: str):
    """None, or an instance of ``cls`` (``what`` says what it is, for the message)."""
    if value is not None and not isinstance(value, cls):
        raise TypeError(f"{name}: expected {what} (or None), got {describe(value)}")
    return value


def callable_arg(value, name: str, what: str):
    """None, or something to call."""
    if value is not None and not callable(value):
        raise TypeError(f"{name}: expected {what} (or None), got {describe(value)}")
    return value
