"""The contour tracker's stages and what its stage machine (`tactile_drake.control.contour_stages`)
carries: the stage indices and names, what the stages keep between ticks (`TrackerState`), what
one tick reads (`TrackerReading`), what a stage's step and a whole tick decide (`StepResult`,
`TickResult`), and when the task is over (`task_finished`). Plain data: no plant, no port."""

import dataclasses
from typing import Callable

import numpy as np

from tactile_drake.perception.contact_estimation import ESTIMATE

# The stages, in the order a run passes them (blocked: the upper arm met the object; led_away:
# the outline led the arm away from its target).
FREE, BACK_OFF, PROBE, FOLLOW, REACHED, FAULT, BLOCKED, LED_AWAY = range(8)
STAGE_NAMES = ("free", "back_off", "probe", "follow", "reached", "fault", "blocked", "led_away")


def task_finished(stage: int, since_s: float, time_s: float, clear_s: float) -> bool:
    """Whether the avoidance is over: reached, fault-stopped, led away, or blocked with the flag
    down for `clear_s` (since `since_s`, -1 while it is up), the upper arm turned off the object."""
    return stage in (REACHED, FAULT, LED_AWAY) or (stage == BLOCKED and since_s >= 0 and time_s - since_s >= clear_s)


@dataclasses.dataclass
class TrackerState:
    """What the stages keep between ticks, besides the stage itself. A step returns a new one
    (`replace`) and changes neither the one it was given nor its arrays."""

    desired_rad: np.ndarray  # theta_d for the joint impedance: the integral of the rates
    rate_rad_per_s: np.ndarray  # the desired angles' rate (the stages' rate through the lag)
    stiffness_nm_per_rad: np.ndarray  # K for the joint impedance
    torque_integral_nm_s: np.ndarray  # back_off: the external torques integrated since `held_since_s`
    push: np.ndarray  # follow: the direction of the force on the arm it uses (through its lag)
    # The stage's timer, its meaning the stage's: back_off and blocked, when the flag last dropped
    # (-1 while it is up); probe, when it began; follow, when the arm last touched.
    since_s: float = 0.0
    press_sign: float = 0.0  # the elbow's way into the object (+1 or -1), from the first contact
    held_since_s: float = 0.0  # back_off: when the flag came up (again)
    probe_end_s: float = 0.0  # when the probe ended (the stiffness blends from there)
    follow_start_s: float = 0.0  # when the following began (the heading is kept from a while after)
    # follow: the contact's distance from the elbow that it uses (0 before the first), m
    distance_m: float = 0.0
    force_integral_n_s: float = 0.0  # follow: the force loop's integral of its error
    over_limit_s: float = 0.0  # how long the external torque has been over the safety limit
    back_off_turned_rad: float = 0.0  # back_off: how far the elbow has turned out
    back_off_peak_n: float = 0.0  # back_off: the largest |F| over its first back_off_check_rad
    back_off_turns: float = 0.0  # back_off: how often its way has turned round (at most once)
    holding: float = 0.0  # follow: 1 while the force loop holds |F| on the object (the target beyond it)
    # follow: |F| through the contact direction's lag (normal_time_constant_s), for the release
    force_lagged_n: float = 0.0
    indentation_m: float = 0.0  # how far the surface is pressed in (0 before the estimate)
    # follow: the nearest the desired angles came to the target while following (0: not yet)
    closest_to_target_rad: float = 0.0

    @classmethod
    def at_start(cls, start_angles_rad, nominal_stiffness_nm_per_rad) -> "TrackerState":
        """At rest at the start angles, with the nominal stiffness, nothing touched yet."""
        desired = np.array(start_angles_rad, dtype=float)
        n = len(desired)
        stiffness = np.broadcast_to(np.asarray(nominal_stiffness_nm_per_rad, dtype=float), (n,)).copy()
        return cls(desired, np.zeros(n), stiffness, np.zeros(n), np.zeros(3))

    def replace(self, **changes) -> "TrackerState":
        """A copy with these fields changed: `dataclasses.replace` without its per-field work
        (which costs two to four times as much, and a tick replaces the state two or three times)."""
        if not changes.keys() <= _STATE_FIELDS:
            raise TypeError(f"TrackerState has no field {sorted(changes.keys() - _STATE_FIELDS)}")
        copy = object.__new__(TrackerState)
        copy.__dict__.update(self.__dict__, **changes)
        return copy


_STATE_FIELDS = frozenset(field.name for field in dataclasses.fields(TrackerState))


@dataclasses.dataclass
class TrackerReading:
    """What one tick reads from the tracker's ports, once, and the arm model at those link angles.

    The model's results are callables, evaluated only by a stage that needs them (a look-up costs
    more than the rest of a tick): a unit test gives them as plain numbers."""

    time_s: float
    link_rad: np.ndarray  # the observer's link angles
    external_torque_nm: np.ndarray  # the observer's external torques
    estimate: np.ndarray  # the contact estimator's ESTIMATE vector
    contact: bool  # the observer's contact flag
    force_n: float  # the estimator's running |F|, N
    push_direction: np.ndarray  # the estimator's running direction of the force on the arm
    contact_distance_m: float  # the estimator's running contact distance from the elbow
    fault: bool  # the fault monitor's flag (a sensor has failed)
    forearm_line_m: Callable[[], tuple]  # () -> the forearm's axis in the world: (elbow, tip) positions
    forearm_jacobian: Callable[[float], np.ndarray]  # d (m from the elbow) -> that axis point's J (3 x n)

    @property
    def known(self) -> bool:
        """The object's stiffness is measured (the estimate is done)."""
        return bool(self.estimate[ESTIMATE["done"]])


@dataclasses.dataclass
class StepResult:
    """What one stage's step decided: the next stage (its own to stay), the kept values after
    the step, and the rates and force that the shared tail (`finish_tick`) turns into outputs."""

    stage: int
    state: TrackerState
    wanted_rad_per_s: np.ndarray  # the stage's rate of the desired angles (through the lag)
    correction_rad_per_s: np.ndarray  # the force loop's rate (outside the lag)
    force_n: float  # |F|: the estimator's, or the following's own reading


@dataclasses.dataclass
class TickResult:
    """A whole tick's outcome: the stage and the kept values to hold, and the outputs that are
    not among them (the desired angles, stiffness, indentation and contact distance are)."""

    stage: int
    state: TrackerState
    measure: bool  # probing (for the estimator)
    following: bool  # following the outline in contact at a steady force (for the shape gatherer)
    force_n: float  # the force magnitude the tracker holds, N
    finished: bool  # the task is over (`task_finished`)
