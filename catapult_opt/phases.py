"""The phases of one launch and the events that end them.

    power stroke   (0) -> (1)   x0 > x > 0, cords contract, UAV aboard
    inertial run   (1) -> (2)   0 > x > release position, cords re-stretch, UAV aboard
    braking        (2) -> (3)   UAV released, brake on, until the farthest point
    oscillation    (3) -> rest  back and forth about (1) until friction holds

An event is ``("x", value)``, the trolley reaching a position, or
``("v", 0)``, the trolley stopping (a turning point).
"""

from __future__ import annotations

from dataclasses import dataclass

from .dynamics import Mode, side_of

POWER_STROKE = "power stroke"
INERTIAL_RUN = "inertial run"
BRAKING = "braking"
OSCILLATION = "oscillation"
PHASES = (POWER_STROKE, INERTIAL_RUN, BRAKING, OSCILLATION)


@dataclass(frozen=True)
class Segment:
    """A stretch of motion in one mode, with the events that can end it."""

    phase: str
    mode: Mode

    def events(self, release_position: float) -> tuple[tuple[str, float], ...]:
        """The events that end this segment: ``("x", value)`` or ``("v", 0.0)``."""
        stop = ("v", 0.0)
        if self.phase == INERTIAL_RUN:
            return (("x", release_position), stop)
        if self.phase == BRAKING:
            return (stop,)
        # power stroke and oscillation: crossing position (1) switches the cord branch
        crosses = (self.mode.side > 0) == (self.mode.direction < 0)
        return (("x", 0.0), stop) if crosses else (stop,)


LAUNCH = Segment(POWER_STROKE, Mode(aboard=True, side=1, direction=-1))
#: The launch phases in order, as the optimiser transcribes them.
LAUNCH_SEQUENCE = (
    LAUNCH,
    Segment(INERTIAL_RUN, Mode(aboard=True, side=-1, direction=-1)),
    Segment(BRAKING, Mode(aboard=False, side=-1, direction=-1)),
)


def launch_end(segment: Segment, release_position) -> tuple[str, object]:
    """The event that ends a phase of `LAUNCH_SEQUENCE` (the first it can end with).

    The power stroke ends at position (1), ``("x", 0)``; the inertial run at
    release, ``("x", release_position)``; braking at the farthest point (3),
    ``("v", 0)``.  ``release_position`` may be a number or an expression.
    """
    return segment.events(release_position)[0]


def one_way(segment: Segment) -> dict[str, int]:
    """The signs a launch phase's nodes must keep: ``{"v": +-1}`` and, where needed, ``"x"``.

    Within one mode the trolley moves one way and stays on its side of
    position (1).  A phase that ends at a position event (the power stroke at
    position (1), the inertial run at release) is bounded to its side, so
    that no node strays past the event into the next mode; braking, which
    starts past the release position and ends at a turning point, stays on
    its side by its one-way motion alone, and a bound there would only be
    one more the solver must keep (it cost a warm solve an iteration).
    """
    signs = {"v": segment.mode.direction}
    if launch_end(segment, 0.0)[0] == "x":
        signs["x"] = segment.mode.side
    return signs


#: state index of each event kind
STATE = {"x": 0, "v": 1}


def after_position_event(segment: Segment) -> Segment:
    """The segment that follows an ``x`` event of ``segment``."""
    if segment.phase == POWER_STROKE:
        return LAUNCH_SEQUENCE[1]
    if segment.phase == INERTIAL_RUN:  # release: the UAV leaves, the brake closes
        return LAUNCH_SEQUENCE[2]
    m = segment.mode
    return Segment(OSCILLATION, Mode(m.aboard, -m.side, m.direction))


def after_turning_point(x: float, direction: int) -> Segment:
    """The oscillation segment that starts at a turning point at ``x``."""
    return Segment(OSCILLATION, Mode(False, side_of(x), direction))
