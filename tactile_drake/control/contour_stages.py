"""The stage machine of tactile obstacle avoidance (seed 000 section IV, Figs. 8-9), as plain code:
one function per stage, from what a tick reads (`TrackerReading`) and what the stages keep between
ticks (`TrackerState`) to what the tick decides, its transition explicit (`StepResult.stage`);
`finish_tick` is what every stage shares. The stages, their names and the machine's data are
`tactile_drake.control.contour_state`, its parameters `tactile_drake.control.contour_params`, and
the motion math that the stages call `tactile_drake.control.contour_motion`. The system that reads
the ports and holds the state is `tactile_drake.control.contour_tracker.ContourTracker`; nothing
here reads a plant or a port: the arm model's results that a stage needs come in the reading, as
callables evaluated only where a stage uses them.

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

import numpy as np

from tactile_drake.base.filters import euler_low_pass_gain, low_pass_step
from tactile_drake.control.contour_following import on_upper_arm, press_sign, toward_target_rate
from tactile_drake.control.contour_motion import (
    along_outline,
    class_stiffness_nm_per_rad,
    elbow_press_rate,
    kept_place_force_n,
    probe_settled,
    side_normal_in_joint_space,
    upper_arm_joints,
)
from tactile_drake.control.contour_params import ContourTrackerParams
from tactile_drake.control.contour_state import (
    BACK_OFF,
    BLOCKED,
    FAULT,
    FOLLOW,
    FREE,
    LED_AWAY,
    PROBE,
    REACHED,
    StepResult,
    TickResult,
    TrackerReading,
    TrackerState,
    task_finished,
)
from tactile_drake.perception.contact_estimation import indentation_from_estimate_m


def touching(reading: TrackerReading, params: ContourTrackerParams) -> bool:
    """The flag up, with |F| over the release fraction of the set value."""
    return reading.contact and reading.force_n >= params.release_force_fraction * params.force_setpoint_n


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
    lagged = low_pass_step(state.force_lagged_n, force, euler_low_pass_gain(T, p.normal_time_constant_s))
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
    rate = low_pass_step(state.rate_rad_per_s, step.wanted_rad_per_s, euler_low_pass_gain(T, p.rate_time_constant_s))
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