"""The stage machine of tactile obstacle avoidance (seed 000 section IV, Figs. 8-9), as plain code:
one function per stage, from what a tick reads (`TrackerReading`) and what the stages keep between
ticks (`TrackerState`) to what the tick decides, its transition explicit (`StepResult.stage`);
`finish_tick` is what every stage shares. The system that reads the ports and holds the state is
`tactile_drake.control.contour_tracker.ContourTracker`; nothing here reads a plant or a port: the
arm model's results that a stage needs come in the reading, as callables evaluated only where a
stage uses them.

The arm reaches for a target, and when it meets an unknown obstacle, follows its outline at a
constant contact force until the target is free. Stages:

free      the desired angles move toward the target at constant joint-space speed (slower
          until the first contact: the impact's force grows with the speed);
back_off  on the first contact (the observer's flag) the elbow turns back, the way that all
          joints' torques say (`press_sign`), until the flag has been down for
          `back_off_clear_s`;
probe     the elbow alone turns back into the object at the probe speed, the impedance stiff,
          while the contact estimator measures the object's stiffness (seed eqs. 2-6);
follow    with the joint stiffness set from the object's class (softer against dangerous
          ones), the desired angles move along the outline: the target's rate with its part
          into the object removed, plus a force loop (proportional and integral) along the
          contact's joint-space normal that holds |F| at the set value
          (tactile_drake.control.contour_following). The contact may be on the forearm's side or
          on its rounded tip, as the estimator tells; its direction goes through a short
          lag (`normal_time_constant_s`). After `heading_after_s` the direction of travel
          along the outline is kept (a bug algorithm's heading), so that where the target
          lies straight through the object the arm goes on round it rather than dithering.
          Once the target's rate leaves the object the force loop lets go, and when |F| has
          stayed under `release_force_fraction` of the set value for `release_s` the arm
          is free;
reached   the target is reached: hold;
fault     an external torque stayed over the safety limit, or the fault monitor saw a sensor
          fail (its flag): hold the link angles of that moment, the stiffness
          `fault_stiffness_ratio` times the nominal, and move no further (the joint
          impedance, given the monitor's flag too, then holds its motors softly without the
          torques);
blocked   the first contact was on the upper arm (`on_upper_arm`: its flag stays up through
          `upper_arm_confirm_s` of backing off, and the elbow feels none of it): the upper
          arm's joints turn the way the object pushes them until the flag has been down for
          `back_off_clear_s`, then hold. In the arm's plane the shoulder alone carries
          the upper arm, so there is no way round the object: the target is blocked;
led_away  while following, the desired angles came `lead_away_rad` further from the target than
          the nearest they came: the outline leads away from the target; hold there.

A contact after the stiffness is known goes straight to `follow`. A stage entered from free takes
its first step in the same tick (`stage_step`); one entered from any other stage, in the next.
The stages see the observer's link angles, contact flag and external torques and the estimator's
outputs only.
"""

import dataclasses
from typing import Callable

import numpy as np

from tactile_drake.base.vector3 import cross
from tactile_drake.control.contour_following import (
    contact_normal_in_joint_space,
    force_correction_rate,
    force_from_joint_torque_n,
    low_pass_direction,
    on_upper_arm,
    press_sign,
    series_contact_stiffness_n_per_m,
    tangential_rate,
    toward_target_rate,
)
from tactile_drake.control.joint_impedance import stiffness_for_class
from tactile_drake.perception.contact_estimation import ESTIMATE, indentation_from_estimate_m

# The stages, in the order a run passes them (blocked: the upper arm met the object; led_away:
# the outline led the arm away from its target).
FREE, BACK_OFF, PROBE, FOLLOW, REACHED, FAULT, BLOCKED, LED_AWAY = range(8)
STAGE_NAMES = ("free", "back_off", "probe", "follow", "reached", "fault", "blocked", "led_away")


@dataclasses.dataclass(frozen=True)
class ContourTrackerParams:
    """How the tracker moves (all angles in radians)."""

    target_rad: np.ndarray  # link angles to reach, per joint
    moving_joints: np.ndarray  # 1 for the joints that move (others hold their start), per joint
    speed_rad_per_s: float  # joint-space speed of the following and of the free motion after it
    approach_speed_rad_per_s: float  # joint-space speed of the free motion until the first contact
    force_setpoint_n: float  # |F| held while following the outline
    nominal_stiffness_nm_per_rad: np.ndarray  # joint impedance before and against safe objects
    start_s: float = 0.1  # hold still this long first (the observers tare)
    start_ramp_s: float = 0.5  # then ease the free motion's speed in over this long
    probe_speed_rad_per_s: float = np.radians(3.0)  # the stiffness probe's elbow speed (seed Fig. 3)
    # The estimator measures once the probing joint's rate is within this fraction of the probe
    # speed (`probe_settled`).
    probe_settle_fraction: float = 0.1
    probe_joint: int = 3  # the joint that probes (the elbow)
    # The impedance while probing: stiff, so that the arm's compliance is its springs' and motor
    # loops' (the estimator's k_r model), Nm/rad.
    probe_stiffness_nm_per_rad: float = 5000.0
    # The desired angles' rate follows each stage's rate through a first-order lag of this time
    # constant: an elastic-joint arm rings on its springs after a step in velocity.
    rate_time_constant_s: float = 0.1
    back_off_clear_s: float = 0.3  # after the first contact, back off this long past its release
    release_s: float = 0.1  # the contact lost this long ends the following
    # While following, the contact is lost where |F| falls below this fraction of the set value:
    # after a large motion the sensors' non-linearity leaves offsets of a few hundredths of a
    # newton-metre that can hold the observer's flag up in free space.
    release_force_fraction: float = 0.2
    force_time_constant_s: float = 0.3  # of the force loop, against the estimated stiffness
    max_correction_rate_rad_per_s: float = 0.2
    # Where the forearm stands within this of square to the upper arm (|cos| of their angle),
    # tau_1 / tau_4 hardly depends on the contact's place: the last distance found is kept.
    min_localization_cos: float = 0.4
    stiffness_blend_s: float = 0.5  # after the probe, the stiffness moves to the class's over this long
    # After following this long the direction of travel along the outline is kept (a bug
    # algorithm's heading): where the target lies straight through the object, the arm goes on.
    heading_after_s: float = 0.5
    # The contact's direction, read from the torques, goes through a first-order lag of this
    # time constant: the torques carry the arm's own inertial torques too, and fed straight into
    # the directions of motion and of the force loop they close a loop that rings at 4-7 Hz
    # against a stiff surface under a sliding tip. An outline turns the direction far slower.
    normal_time_constant_s: float = 0.1
    # Contact points are gathered while |F| is within this fraction of the set value (a point
    # from two lines at different indentations is off along the line) ...
    steady_force_fraction: float = 0.2
    # ... or while the indentation at |F| is within this of the one at the set value, by the
    # estimate's contact law: against a stiff object a force off its set value hardly moves the
    # surface, and the pair of lines 2 degrees apart (PAIR_TURN_RAD) that makes a point moves by
    # this over sin(2 deg), 2.9 mm.
    steady_indentation_m: float = 1e-4
    # A contact flag held without a break for this long while backing off with the elbow, the
    # elbow's external torque under this share of the upper arm's joints' (both integrated over
    # that time), is on the upper arm: backing off relieves a forearm contact, and its flag
    # drops or flickers as the force fades (a forearm contact on sponge in the reach into a box,
    # flickering, had its elbow's integral cancel out).
    upper_arm_confirm_s: float = 0.3
    # Backing off relieves the contact: an impact's force peaks within the lag's 0.1 s, while the
    # elbow turns out by well under a degree. Where, once the elbow has turned out by this much,
    # the force is over both its peak until then and `back_off_force_rise_n`, the elbow presses
    # in instead (a first touch whose torques misled `press_sign`): its way turns round, once.
    back_off_check_rad: float = np.radians(1.5)
    back_off_force_rise_n: float = 1.0
    upper_arm_torque_ratio: float = 0.05
    safety_torque_nm: float = 2.5  # a larger external torque at any joint stops the arm (fault) ...
    safety_time_s: float = 0.02  # ... when it lasts this long (an impact's spike does not)
    # In the fault stage (the safety limit, or the fault monitor's flag) the arm holds where it is
    # with this share of the nominal joint stiffness: it gives way, and pushes nothing further.
    fault_stiffness_ratio: float = 0.1
    target_tolerance_rad: float = 0.01  # desired and measured angles this near the target: reached
    # Following ends in led_away where the desired angles have come this much further from the
    # target (joint-space norm) than the nearest they came while following: the outline leads
    # away from the target, which a bug algorithm's kept heading would follow round for ever.
    lead_away_rad: float = np.radians(20.0)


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


def probe_settled(rate_rad_per_s, wanted_rad_per_s, params: ContourTrackerParams) -> bool:
    """Whether the probing joint's rate has settled on the probe's (within
    `probe_settle_fraction` of the probe speed): the probe starts from the back-off's way out at
    the set speed, and while the rate lag turns the elbow round its inertial torques, 0.02 Nm and
    more, are read as external (the gravity observer does not model accelerations). A contact's
    torque levels are the window's forces times the lever, 0.026 Nm at 3 N on a lever of 9 mm: a
    stop read as a contact near the elbow had passed them, and its estimate (4 MN/m) then left
    the force loop too slow to let go of a stiff table (11 N)."""
    j = params.probe_joint
    return bool(abs(float(rate_rad_per_s[j]) - float(wanted_rad_per_s[j])) <= params.probe_settle_fraction * params.probe_speed_rad_per_s)


def lag_fraction(period_s: float, time_constant_s: float) -> float:
    """How far one step of a first-order lag moves toward its input: the period over the time
    constant, at most 1; 1 (no lag) for a time constant of 0."""
    return min(1.0, period_s / time_constant_s) if time_constant_s > 0 else 1.0


def touching(reading: TrackerReading, params: ContourTrackerParams) -> bool:
    """The flag up, with |F| over the release fraction of the set value."""
    return reading.contact and reading.force_n >= params.release_force_fraction * params.force_setpoint_n


def class_stiffness_nm_per_rad(params: ContourTrackerParams, estimate, seconds_since_probe: float) -> np.ndarray:
    """The class's stiffness (`stiffness_for_class`), reached from the probe's by a geometric
    blend over `stiffness_blend_s`."""
    target = stiffness_for_class(params.nominal_stiffness_nm_per_rad, bool(estimate[ESTIMATE["dangerous"]]))
    blend = np.clip(seconds_since_probe / params.stiffness_blend_s, 0.0, 1.0) if params.stiffness_blend_s > 0 else 1.0
    return params.probe_stiffness_nm_per_rad ** (1.0 - blend) * target**blend


def side_normal_in_joint_space(elbow_m, tip_m, forearm_jacobian: Callable[[float], np.ndarray]) -> np.ndarray:
    """g = J_c^T n at the middle of the forearm, n its side's normal in the arm's plane (y x axis)."""
    normal = cross([0.0, 1.0, 0.0], tip_m - elbow_m)
    J = forearm_jacobian(0.5 * np.linalg.norm(tip_m - elbow_m))
    return contact_normal_in_joint_space(J, normal / np.linalg.norm(normal))


def upper_arm_joints(params: ContourTrackerParams, num_joints: int) -> np.ndarray:
    """1 for the joints that carry the upper arm: those before the elbow that move."""
    return np.asarray(params.moving_joints, dtype=float) * (np.arange(num_joints) < params.probe_joint)


def elbow_press_rate(state: TrackerState, params: ContourTrackerParams) -> np.ndarray:
    """The elbow's unit rate that presses into the object (`press_sign`)."""
    elbow = np.zeros(len(state.desired_rad))
    elbow[params.probe_joint] = state.press_sign
    return elbow


def released_for_s(contact: bool, since_s: float, time_s: float):
    """The timer `since_s` kept at the time the flag last dropped (-1 while it is up), and how
    long the flag has been down (None while it is up): (since_s, released_s)."""
    if contact:
        return -1.0, None
    if since_s < 0:
        since_s = time_s
    return since_s, time_s - since_s


def _result(stage: int, state: TrackerState, reading: TrackerReading, wanted_rad_per_s=None) -> StepResult:
    """A step's result without the force loop: the stage's rate (none if None), the estimator's |F|."""
    n = len(state.desired_rad)
    wanted = np.zeros(n) if wanted_rad_per_s is None else wanted_rad_per_s
    return StepResult(stage, state, wanted, np.zeros(n), reading.force_n)


def free_step(state: TrackerState, reading: TrackerReading, params: ContourTrackerParams, T: float) -> StepResult:
    """free: toward the target at constant joint-space speed, after `start_s` of holding still
    eased in over `start_ramp_s`; the approach speed until the object's stiffness is known.

    A touch (`touching`) with the stiffness known: to follow, the stiffness the class's (blended
    from the probe's since `probe_end_s`). A flag with the stiffness unknown: to back_off, the
    elbow's way into the object from all joints' torques (`press_sign` against the forearm side's
    joint-space normal), the flag's timer started (`held_since_s`, `torque_integral_nm_s`)."""
    p, t = params, reading.time_s
    if touching(reading, p) and reading.known:
        stiffness = class_stiffness_nm_per_rad(p, reading.estimate, t - state.probe_end_s)
        return _result(FOLLOW, state.replace(since_s=t, follow_start_s=t, stiffness_nm_per_rad=stiffness, force_lagged_n=reading.force_n), reading)
    if reading.contact and not reading.known:
        g = side_normal_in_joint_space(*reading.forearm_line_m(), reading.forearm_jacobian)
        sign = press_sign(reading.external_torque_nm, g, p.probe_joint)
        started = state.replace(
            since_s=-1.0, held_since_s=t, torque_integral_nm_s=np.zeros(len(state.desired_rad)), press_sign=sign,
            back_off_turned_rad=0.0, back_off_peak_n=0.0, back_off_turns=0.0,
        )
        return _result(BACK_OFF, started, reading)
    ease = np.clip((t - p.start_s) / p.start_ramp_s, 0.0, 1.0) if p.start_ramp_s > 0 else float(t >= p.start_s)
    speed = p.speed_rad_per_s if reading.known else p.approach_speed_rad_per_s
    return _result(FREE, state, reading, toward_target_rate(state.desired_rad, p.target_rad, speed * ease))


def back_off_step(state: TrackerState, reading: TrackerReading, params: ContourTrackerParams, T: float) -> StepResult:
    """back_off: the elbow turns out of the object at the set speed (against `press_sign`).

    While the flag is up the external torques are integrated (from `held_since_s`; the flag up
    again after a break starts them over): held `upper_arm_confirm_s` with the elbow's integral
    under `upper_arm_torque_ratio` of the upper arm's joints' (`on_upper_arm`), the contact is on
    the upper arm: to blocked. The flag down `back_off_clear_s`: to probe, the stiffness the
    probe's. Once the elbow has turned out by `back_off_check_rad`, a force over both its peak
    until then and `back_off_force_rise_n` says the elbow presses in: its way turns round, once
    (`back_off_turns`)."""
    p, t = params, reading.time_s
    turned = state.back_off_turned_rad + T * abs(state.rate_rad_per_s[p.probe_joint])
    force = reading.force_n if reading.contact else 0.0
    peak, turns, sign = state.back_off_peak_n, state.back_off_turns, state.press_sign
    if turned < p.back_off_check_rad:
        peak = max(peak, force)
    elif turns == 0.0 and force > max(peak, p.back_off_force_rise_n):
        sign, turns, turned, peak = -sign, 1.0, 0.0, force
    state = state.replace(back_off_turned_rad=turned, back_off_peak_n=peak, back_off_turns=turns, press_sign=sign)
    wanted = -p.speed_rad_per_s * elbow_press_rate(state, p)
    held_since, integral = state.held_since_s, state.torque_integral_nm_s
    if reading.contact and state.since_s >= 0:  # the flag is up again after a break: start over
        held_since, integral = t, np.zeros(len(integral))
    since, released_s = released_for_s(reading.contact, state.since_s, t)
    stage, stiffness = BACK_OFF, state.stiffness_nm_per_rad
    if released_s is None:
        integral = integral + T * reading.external_torque_nm
        upper = np.linalg.norm(upper_arm_joints(p, len(integral)) * integral)
        if t - held_since >= p.upper_arm_confirm_s and on_upper_arm(abs(integral[p.probe_joint]), upper, p.upper_arm_torque_ratio):
            stage = BLOCKED
    elif released_s >= p.back_off_clear_s:
        stage, since = PROBE, t
        stiffness = np.full_like(stiffness, p.probe_stiffness_nm_per_rad)
    after = state.replace(since_s=since, held_since_s=held_since, torque_integral_nm_s=integral, stiffness_nm_per_rad=stiffness)
    return _result(stage, after, reading, wanted)


def blocked_step(state: TrackerState, reading: TrackerReading, params: ContourTrackerParams, T: float) -> StepResult:
    """blocked: away from the object the way its torques pushed the upper arm's joints over the
    back-off (their integral stops there), at the set speed, until the flag has been down
    `back_off_clear_s`; then hold. No way out: the target is blocked."""
    p = params
    since, released_s = released_for_s(reading.contact, state.since_s, reading.time_s)
    wanted = None
    if released_s is None or released_s < p.back_off_clear_s:
        away = upper_arm_joints(p, len(state.desired_rad)) * np.sign(state.torque_integral_nm_s)
        wanted = p.speed_rad_per_s * away / max(np.linalg.norm(away), 1.0)
    return _result(BLOCKED, state.replace(since_s=since), reading, wanted)


def probe_step(state: TrackerState, reading: TrackerReading, params: ContourTrackerParams, T: float) -> StepResult:
    """probe: the elbow turns into the object at the probe speed while the estimator measures;
    once the estimate is done, to follow (the probe's end and the following's start now)."""
    t = reading.time_s
    if reading.known:
        return _result(FOLLOW, state.replace(since_s=t, probe_end_s=t, follow_start_s=t, force_lagged_n=reading.force_n), reading)
    return _result(PROBE, state, reading, params.probe_speed_rad_per_s * elbow_press_rate(state, params))


def follow_step(state: TrackerState, reading: TrackerReading, params: ContourTrackerParams, T: float) -> StepResult:
    """follow: the stiffness the class's (blended from the probe's); while the flag is up and the
    arm touches, or touched less than `release_s` ago, along the outline (`along_outline`), the
    heading kept after `heading_after_s`; not touched for `release_s`: to free. Where the desired
    angles have come `lead_away_rad` further from the target than the nearest they came while
    following: to led_away, which holds where it is (the target is blocked).

    Touching is |F|, read off the elbow as the force loop reads it, through the same lag as the
    contact's direction (`normal_time_constant_s`) over the release fraction: the torques carry
    the arm's own ringing too (after a stiff edge lets go, 8 Hz and 0.3 Nm at the shoulder), whose
    spikes of |F|, taken one sample at a time, had held the following on in free space, and the
    force loop, pushing after a contact that was gone, fed the ringing up to the safety limit."""
    p, t = params, reading.time_s
    stiffness = class_stiffness_nm_per_rad(p, reading.estimate, t - state.probe_end_s)
    # |F| as the force loop reads it, off the elbow at the contact kept so far: the estimator's
    # |F| fits every joint, the shoulder's ringing too.
    force = kept_place_force_n(state, reading, p) if reading.contact else 0.0
    lagged = state.force_lagged_n + lag_fraction(T, p.normal_time_constant_s) * (force - state.force_lagged_n)
    state = state.replace(force_lagged_n=lagged)
    is_touching = reading.contact and lagged >= p.release_force_fraction * p.force_setpoint_n
    if reading.contact and (is_touching or t - state.since_s < p.release_s):
        since = t if is_touching else state.since_s
        distance = float(np.linalg.norm(state.desired_rad - p.target_rad))
        closest = distance if state.closest_to_target_rad <= 0.0 else min(state.closest_to_target_rad, distance)
        if distance > closest + p.lead_away_rad:  # the outline leads away: hold here
            return _result(LED_AWAY, state.replace(since_s=since, stiffness_nm_per_rad=stiffness), reading)
        heading = state.rate_rad_per_s if t - state.follow_start_s >= p.heading_after_s else None
        wanted, correction, force, kept = along_outline(state, reading, params, T, stiffness, heading, force)
        return StepResult(FOLLOW, state.replace(since_s=since, stiffness_nm_per_rad=stiffness, closest_to_target_rad=closest, **kept), wanted, correction, force)
    stage = FREE if t - state.since_s >= p.release_s else FOLLOW
    return _result(stage, state.replace(stiffness_nm_per_rad=stiffness), reading)


def along_outline(state: TrackerState, reading: TrackerReading, params: ContourTrackerParams, T: float, stiffness_nm_per_rad, heading=None, kept_place_force=None):
    """One step of following the outline (seed 000 IV; tactile_drake.control.contour_following): the
    target's rate with its part into the object removed, and the force loop's rate along the
    contact's joint-space normal g = J_c^T n while the target lies beyond the object, from |F| read
    off the elbow's torque at the contact distance (the estimator's |F| where its lever is too
    short), against the object's stiffness in series with the joint stiffness
    `stiffness_nm_per_rad`. The state's `distance_m` and `push` keep the contact's place and
    direction where the torques cannot tell them (the torque ratio near square, or |F| read at
    the kept place, `kept_place_force` when the caller has it, too small for the place to stand
    out of the sensors' errors), `force_integral_n_s` the force loop's integral of its error;
    `heading` (or None) is the motion along the outline so far.

    Returns (the rate along the outline, the force loop's rate, |F| in N, those fields' new
    values, and `holding`, as a dict)."""
    p = params
    force = reading.force_n
    distance = reading.contact_distance_m
    push = reading.push_direction
    if p.normal_time_constant_s > 0 and np.linalg.norm(state.push) > 0:
        push = low_pass_direction(state.push, push, T / p.normal_time_constant_s)
    known_place = state.distance_m > 0
    if known_place and abs(np.cos(reading.link_rad[p.probe_joint])) < p.min_localization_cos:
        distance = state.distance_m
    if kept_place_force is None:
        kept_place_force = kept_place_force_n(state, reading, p)
    if known_place and kept_place_force < p.release_force_fraction * p.force_setpoint_n:
        distance, push = state.distance_m, state.push
    g = contact_normal_in_joint_space(reading.forearm_jacobian(distance), push) * p.moving_joints
    elbow_force = force_from_joint_torque_n(reading.external_torque_nm, g, p.probe_joint)
    force = force if elbow_force is None else elbow_force
    toward = toward_target_rate(state.desired_rad, p.target_rad, p.speed_rad_per_s)
    correction = np.zeros_like(state.desired_rad)
    integral = state.force_integral_n_s
    if toward @ g <= 0.0:  # the target lies beyond the object: hold the force on it
        k = series_contact_stiffness_n_per_m(reading.estimate[ESTIMATE["object_stiffness_n_per_m"]], g, stiffness_nm_per_rad)
        correction = force_correction_rate(force, p.force_setpoint_n, g, k, p.force_time_constant_s, p.max_correction_rate_rad_per_s, integral)
        if np.linalg.norm(correction) < p.max_correction_rate_rad_per_s:  # no wind-up while clipped
            bound = 4.0 * p.force_time_constant_s * p.force_setpoint_n  # its term at most F_set
            integral = float(np.clip(integral + T * (force - p.force_setpoint_n), -bound, bound))
    else:
        integral = 0.0
    holding = toward @ g <= 0.0
    kept = {"distance_m": float(distance), "push": np.array(push, dtype=float), "force_integral_n_s": integral, "holding": float(holding)}
    return tangential_rate(toward, g, heading), correction, force, kept


def kept_place_force_n(state: TrackerState, reading: TrackerReading, params: ContourTrackerParams) -> float:
    """|F| read off the elbow's torque at the contact's place and direction kept so far (the
    force loop's reading, `force_from_joint_torque_n`), or the estimator's |F| where none is kept
    or the lever is too short. Whether the torques are too small to place the contact anew is
    judged by it, not by the estimator's |F|: that one comes with its own place, and from torques
    a few times their noise the torque ratio puts the place anywhere along the forearm (0.03 to
    0.24 m within 0.2 s, at 0.25 N on a log), and |F| = tau_4 / lever with it, 0.8-1.6 N."""
    if state.distance_m <= 0 or np.linalg.norm(state.push) == 0:
        return reading.force_n
    g = contact_normal_in_joint_space(reading.forearm_jacobian(state.distance_m), state.push) * params.moving_joints
    force = force_from_joint_torque_n(reading.external_torque_nm, g, params.probe_joint)
    return reading.force_n if force is None else force


# The stages that step (reached and fault hold).
STEPS = {FREE: free_step, BACK_OFF: back_off_step, PROBE: probe_step, FOLLOW: follow_step, BLOCKED: blocked_step}


def stage_step(stage: int, state: TrackerState, reading: TrackerReading, params: ContourTrackerParams, T: float) -> StepResult:
    """The step of the tick's stage; a stage entered from free takes its first step in the same
    tick, one entered from any other stage in the next. Reached and fault: a step that holds."""
    if stage not in STEPS:
        return _result(stage, state, reading)
    step = STEPS[stage](state, reading, params, T)
    if stage == FREE and step.stage != FREE:
        step = STEPS[step.stage](step.state, reading, params, T)
    return step


def finish_tick(stage_before: int, step: StepResult, reading: TrackerReading, params: ContourTrackerParams, T: float) -> TickResult:
    """What every stage shares, after its step: the fault monitor's flag (to fault, from any
    stage), the target check (free or follow with the desired and the measured angles within
    `target_tolerance_rad` of the target: to reached), the rate's first-order lag and the
    desired angles' integral of it and of the force loop's rate (period `T`), the safety stop (an
    external torque over `safety_torque_nm` at any joint for `safety_time_s`: to fault, but not
    once reached), the fault hold (entered now, from `stage_before`: the desired angles the link
    angles, the stiffness `fault_stiffness_ratio` times the nominal; then held, no rate, no
    force), the indentation at the present force (once the estimate is done), and the outputs."""
    p, state, stage = params, step.state, step.stage
    if reading.fault:
        stage = FAULT
    desired, stiffness, correction = state.desired_rad, state.stiffness_nm_per_rad, step.correction_rad_per_s
    if stage in (FREE, FOLLOW) and np.all(np.abs(desired - p.target_rad) < p.target_tolerance_rad) and np.all(
        np.abs(reading.link_rad - p.target_rad) < p.target_tolerance_rad
    ):
        stage = REACHED
    rate = state.rate_rad_per_s + lag_fraction(T, p.rate_time_constant_s) * (step.wanted_rad_per_s - state.rate_rad_per_s)
    force = step.force_n if reading.contact and stage in (PROBE, FOLLOW) else 0.0
    over_limit = 0.0
    if np.max(np.abs(reading.external_torque_nm)) > p.safety_torque_nm:
        over_limit = state.over_limit_s + T
        if over_limit >= p.safety_time_s and stage != REACHED:
            stage = FAULT
    if stage == FAULT:
        if stage_before != FAULT:  # entered now: hold here, soft
            desired = reading.link_rad
            stiffness = p.fault_stiffness_ratio * np.asarray(p.nominal_stiffness_nm_per_rad, dtype=float)
        rate, correction, force = np.zeros_like(rate), np.zeros_like(rate), 0.0
    indentation = indentation_from_estimate_m(force, reading.estimate) if reading.known else state.indentation_m
    steady = abs(force - p.force_setpoint_n) <= p.steady_force_fraction * p.force_setpoint_n or (
        reading.known and force >= 0.5 * p.force_setpoint_n and abs(indentation - indentation_from_estimate_m(p.force_setpoint_n, reading.estimate)) <= p.steady_indentation_m
    )
    after = state.replace(
        desired_rad=desired + T * (rate + correction),
        rate_rad_per_s=rate,
        stiffness_nm_per_rad=stiffness,
        over_limit_s=over_limit,
        indentation_m=indentation,
        force_integral_n_s=state.force_integral_n_s if stage == FOLLOW else 0.0,
        holding=state.holding if stage == FOLLOW and reading.contact else 0.0,
    )
    return TickResult(
        stage=stage,
        state=after,
        measure=stage == PROBE and probe_settled(after.rate_rad_per_s, step.wanted_rad_per_s, p),
        following=stage == FOLLOW and reading.contact and steady,
        force_n=force,
        finished=task_finished(stage, state.since_s, reading.time_s, p.back_off_clear_s),
    )


def tracker_tick(stage: int, state: TrackerState, reading: TrackerReading, params: ContourTrackerParams, T: float) -> TickResult:
    """One tick of the stage machine: the stage's step (`stage_step`), then the shared tail
    (`finish_tick`)."""
    return finish_tick(stage, stage_step(stage, state, reading, params, T), reading, params, T)
