"""Interrupts (SIGINT, SIGTERM): recorded when they arrive, acted on between solves.

CasADi checks for Ctrl-C inside its own calls and turns the KeyboardInterrupt
that Python's default handler raises into a warning, a RuntimeError or a
solver status, which a retry can then swallow.  So while a command runs (the
command line runs each one so, and the API's long calls are `stoppable`),
`deferred` replaces the handlers of SIGINT and SIGTERM by one that only
records the signal, and `check` raises `Interrupted` from it.  `check` is
called after every NLP solve and every simulated segment, between sweep
points and reliability blocks, and while a large NLP is built: whatever CasADi
did with the signal, the run stops at the next of those, in a state where
every finished point can be kept.  During a solve (`solving`) the signal also
ends the solve, so that a long one stops within an IPOPT iteration.  Outside
`deferred`, `check` costs a list look-up and does nothing.
"""

from __future__ import annotations

import functools
import os
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

import casadi

#: the signals a run stops on
SIGNALS = (signal.SIGINT, signal.SIGTERM)

_received: list[int] = []  # signals recorded and not yet acted on, oldest first
_depth = 0                 # nesting of `deferred`
_solving = False           # inside `solving`
_CASADI = os.path.dirname(casadi.__file__)  # frames of CasADi's calls are in its package


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal.

    A KeyboardInterrupt, so that code which stops on Ctrl-C stops on it too.

    Attributes
    ----------
    signum : int
        The signal (``signal.SIGINT`` or ``signal.SIGTERM``).
    """

    def __init__(self, signum: int = signal.SIGINT, message: str | None = None):
        self.signum = int(signum)
        super().__init__(message or f"stopped by {signal.Signals(self.signum).name}")

    @property
    def exit_code(self) -> int:
        """The shell's code for a process ended by the signal: 130 (SIGINT), 143 (SIGTERM)."""
        return 128 + self.signum


def check() -> None:
    """Raise `Interrupted` if a signal was recorded by `deferred`'s handler.

    The signal is then acted on: the exception carries it, and the next
    check raises again only for a signal that comes after it.
    """
    if _received:
        signum = _received[0]
        _received.clear()
        raise Interrupted(signum)


def _record(signum: int, frame) -> None:
    _received.append(signum)
    # inside a solver call, in CasADi's own code (it looks for signals at every IPOPT
    # iteration): a KeyboardInterrupt makes it end the solve; anywhere else, nothing
    # is raised, so no state of ours is left half changed
    if _solving and frame is not None and frame.f_code.co_filename.startswith(_CASADI):
        raise KeyboardInterrupt


@contextmanager
def solving() -> Iterator[None]:
    """Around an NLP solver call: a signal recorded during it also ends the solve.

    IPOPT, through CasADi, looks for Python's signals at every iteration and
    ends the solve on a KeyboardInterrupt; the handler of `deferred` raises one
    only here, so a long solve stops within an iteration rather than at its
    end.  Whatever CasADi then made of it (a status, a warning, an error), the
    block ends with `Interrupted`.
    """
    global _solving
    check()  # a signal recorded before (while the NLP was built): do not start
    outer = _solving
    try:
        _solving = True
        yield
    except BaseException:
        if not _received:  # not ours: let it go
            raise
    finally:
        _solving = outer
    check()


@contextmanager
def deferred() -> Iterator[None]:
    """Record SIGINT and SIGTERM instead of acting on them, for the ``with`` block.

    The previous handlers come back at the end.  A signal recorded but not
    yet acted on when the outermost block ends without an error raises
    `Interrupted` there.  A signal the process was started ignoring (a
    background job of a script ignores SIGINT) stays ignored, as the shell
    meant.  Outside the main thread (where Python cannot set handlers) the
    block runs with the handlers as they are.
    """
    global _depth
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    outermost = _depth == 0
    previous = {s: signal.getsignal(s) for s in SIGNALS} if outermost else {}
    previous = {s: h for s, h in previous.items() if h is not signal.SIG_IGN}
    for s in previous:
        signal.signal(s, _record)
    _depth += 1
    try:
        yield
    except BaseException:
        if outermost:  # the error in flight is the answer to any signal recorded
            _received.clear()
        raise
    finally:
        _depth -= 1
        for s, handler in previous.items():
            signal.signal(s, handler if handler is not None else signal.SIG_DFL)
    if outermost and _received:
        signum = _received[0]
        _received.clear()
        raise Interrupted(signum)


def stoppable(function):
    """``function`` run under `deferred`: a signal stops it at the next check.

    For the API's long calls (optimise, calibrate, reliability), so that Ctrl-C
    in a notebook stops them with `Interrupted` whatever IPOPT made of it.
    """
    @functools.wraps(function)
    def run(*args, **kwargs):
        with deferred():
            return function(*args, **kwargs)
    return run
