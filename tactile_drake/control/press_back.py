"""Pressing back into a located contact, as plain code: the phases by which a holding arm, once its
contact point is located, presses it a few millimetres along the point's normal into the object
and back, holding two levels for the stiffness to be measured (`perception.press_stiffness`).

Phases, each a function of the time in it and what the arm perceives:

wait      hold the pose; once the observer has flagged a contact and the isolator has located it
          on a link, its point fixed (not ambiguous: where the torques leave a set of candidate
          points, their normals differ and a press along one of them measures nothing), for
          `settle_s` without a break, take its point, normal and link;
level_0   hold, the first level measured over `measure_s`;
ramp_in   the set point moves along the press direction (`press_direction_rad` at the point) by
          `press_m` along the normal, a smooth ramp over `ramp_s`;
settle    hold the pressed set point `settle_s`;
level_1   hold, the second level measured over `measure_s`;
ramp_out  back to the pose over `ramp_s`;
done      hold the pose until the contact's flag has been down `settle_s`, then wait again.
"""

import dataclasses
import typing

import numpy as np

WAIT, LEVEL_0, RAMP_IN, SETTLE, LEVEL_1, RAMP_OUT, DONE = range(7)
PHASE_NAMES = ("wait", "level_0", "ramp_in", "settle", "level_1", "ramp_out", "done")

# The level each phase holds for the estimator (`perception.press_stiffness.PRESS`'s measuring).
MEASURING = {LEVEL_0: 1.0, LEVEL_1: 2.0}


@dataclasses.dataclass(frozen=True)
class PressBackParams:
    press_m: float = 0.004  # how far the set point presses along the normal, m
    settle_s: float = 0.25  # the contact located this long before the press; the pressed hold's settling
    measure_s: float = 0.15  # each level's measuring window
    ramp_s: float = 0.2  # each ramp's duration


def ramp_fraction(elapsed_s: float, ramp_s: float) -> float:
    """A smooth ramp from 0 to 1 over `ramp_s` (a cubic with zero slope at both ends)."""
    x = min(max(elapsed_s / ramp_s, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


class PressState(typing.NamedTuple):
    phase: int = WAIT
    since_s: float = 0.0  # the phase's start, or (wait, done) the start of the condition's run
    located: bool = False  # wait: the contact located at the last tick; done: its flag down
    link: int = -1
    point_W: tuple = (0.0, 0.0, 0.0)
    normal_W: tuple = (0.0, 0.0, 0.0)


# The phases' durations, by the parameter that sets them.
_TIMED = {LEVEL_0: "measure_s", RAMP_IN: "ramp_s", SETTLE: "settle_s", LEVEL_1: "measure_s", RAMP_OUT: "ramp_s"}


def press_step(state: PressState, t: float, located: bool, contact: bool, link: int, point_W, normal_W, params: PressBackParams) -> PressState:
    """One tick of the phases (module docstring): the next state, from the time `t` (s), whether
    the isolator has the contact `located` (on `link`, at `point_W`, `normal_W` out of the link)
    and the observer's `contact` flag."""
    p = params
    if state.phase == WAIT:
        if not located:
            return state._replace(located=False)
        since = state.since_s if state.located else t
        if t - since >= p.settle_s:
            return PressState(LEVEL_0, t, True, int(link), tuple(np.asarray(point_W, dtype=float)), tuple(np.asarray(normal_W, dtype=float)))
        return state._replace(since_s=since, located=True)
    if state.phase in _TIMED:
        if t - state.since_s >= getattr(p, _TIMED[state.phase]):
            return state._replace(phase=state.phase + 1, since_s=t, located=False)
        return state
    # done: wait again once the flag has been down settle_s
    if contact:
        return state._replace(located=False)
    since = state.since_s if state.located else t
    if t - since >= p.settle_s:
        return PressState()
    return state._replace(since_s=since, located=True)


def pressed_m(state: PressState, t: float, params: PressBackParams) -> float:
    """How far the set point is pressed along the normal at `t` (m)."""
    if state.phase == RAMP_IN:
        return params.press_m * ramp_fraction(t - state.since_s, params.ramp_s)
    if state.phase in (SETTLE, LEVEL_1):
        return params.press_m
    if state.phase == RAMP_OUT:
        return params.press_m * (1.0 - ramp_fraction(t - state.since_s, params.ramp_s))
    return 0.0
