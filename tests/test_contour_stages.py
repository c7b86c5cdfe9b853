"""The contour tracker's stage machine as plain functions (tactile_drake.control.contour_stages): each
transition with plain numbers, no Simulator and no plant.

The arm model is hand-built: the upper arm 0.3 m straight down from the shoulder (the origin), the
forearm 0.25 m long at 60 degrees from it in the x-z plane, axis u = (sin 60, 0, -cos 60). A
positive shoulder turn moves a point p by (-p_z, 0, p_x), a positive elbow turn moves the point d
along the forearm by d (-u_z, 0, u_x); joints 2 and 3 move nothing here. The forearm side's normal
n = y x u = (-0.5, 0, -0.866) gives, at the forearm's middle (d = 0.125 m), g = J^T n =
(-(0.15 + 0.125), 0, 0, -0.125) = (-0.275, 0, 0, -0.125): a force on the arm along n turns both
joints negative.
"""

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from tactile_drake.control.contour_params import ContourTrackerParams
from tactile_drake.control.contour_stages import (
    back_off_step,
    blocked_step,
    finish_tick,
    follow_step,
    free_step,
    probe_step,
    stage_step,
    tracker_tick,
)
from tactile_drake.control.contour_state import (
    BACK_OFF,
    BLOCKED,
    FAULT,
    FOLLOW,
    FREE,
    PROBE,
    REACHED,
    StepResult,
    TrackerReading,
    TrackerState,
)
from tactile_drake.perception.contact_estimation import ESTIMATE

START = np.radians([55.0, 0.0, 0.0, 0.0])
TARGET = np.radians([45.0, 0.0, 0.0, 20.0])
NOMINAL = np.array([60.0, 60.0, 30.0, 30.0])
PARAMS = ContourTrackerParams(
    target_rad=TARGET,
    moving_joints=np.array([1.0, 0.0, 0.0, 1.0]),
    speed_rad_per_s=np.radians(20.0),
    approach_speed_rad_per_s=np.radians(10.0),
    force_setpoint_n=2.0,
    nominal_stiffness_nm_per_rad=NOMINAL,
    probe_joint=3,  # the elbow of the hand-built arm below
    fault_stiffness_ratio=0.1,
)
T = 0.001

UPPER_ARM_M, FOREARM_M = 0.3, 0.25
ELBOW = np.array([0.0, 0.0, -UPPER_ARM_M])
AXIS = np.array([np.sin(np.radians(60.0)), 0.0, -np.cos(np.radians(60.0))])
SIDE_NORMAL = np.array([-0.5, 0.0, -np.sqrt(3.0) / 2.0])  # y x axis


def forearm_jacobian(distance_m):
    p = ELBOW + distance_m * AXIS
    return np.column_stack([[-p[2], 0.0, p[0]], np.zeros(3), np.zeros(3), distance_m * np.array([-AXIS[2], 0.0, AXIS[0]])])


def reading(t=1.0, link=START, external=(0.0, 0.0, 0.0, 0.0), estimate=None, contact=False, force_n=0.0, push=SIDE_NORMAL, distance_m=0.1, fault=False):
    return TrackerReading(
        time_s=t,
        link_rad=np.asarray(link, dtype=float),
        external_torque_nm=np.asarray(external, dtype=float),
        estimate=np.zeros(ESTIMATE.size) if estimate is None else estimate,
        contact=contact,
        force_n=force_n,
        push_direction=np.asarray(push, dtype=float),
        contact_distance_m=distance_m,
        fault=fault,
        forearm_line_m=lambda: (ELBOW, ELBOW + FOREARM_M * AXIS),
        forearm_jacobian=forearm_jacobian,
    )


def known_estimate(dangerous=True, object_stiffness_n_per_m=3000.0):
    estimate = np.zeros(ESTIMATE.size)
    estimate[ESTIMATE["done"]] = 1.0
    estimate[ESTIMATE["object_stiffness_n_per_m"]] = object_stiffness_n_per_m
    estimate[ESTIMATE["dangerous"]] = float(dangerous)
    return estimate


def start(**changes) -> TrackerState:
    return TrackerState.at_start(START, NOMINAL).replace(**changes)


def test_free_motion_eases_in_toward_the_target():
    """Still for the first 0.1 s; at 0.35 s, half-way through the 0.5 s ramp, half the approach
    speed, 5 deg/s, along the straight line to the target (0.39 rad away, beyond the 0.05 rad
    slow-down)."""
    assert np.array_equal(free_step(start(), reading(t=0.05), PARAMS, T).wanted_rad_per_s, np.zeros(4))
    step = free_step(start(), reading(t=0.35), PARAMS, T)
    assert step.stage == FREE
    direction = (TARGET - START) / np.linalg.norm(TARGET - START)
    np.testing.assert_allclose(step.wanted_rad_per_s, np.radians(5.0) * direction, rtol=1e-12)


@pytest.mark.parametrize(
    "external, sign",
    [
        ((0.0, 0.0, 0.0, 0.2), -1.0),  # tau . g = 0.2 (-0.125) < 0: the object on the -n side
        ((0.3, 0.0, 0.0, 0.0), -1.0),  # the shoulder alone feels it (a touch near the elbow): the same side
        ((-0.3, 0.0, 0.0, 0.0), 1.0),  # tau . g = -0.3 (-0.275) > 0: the other side
    ],
)
def test_the_first_flag_with_unknown_stiffness_backs_off(external, sign):
    """The flag, the stiffness unknown: to back_off, the press sign -sign(tau . g) sign(g_4) =
    sign(tau . g) with g = (-0.275, 0, 0, -0.125); the flag's timer from now, its torque integral
    from zero. In the same tick the back-off's own step: the elbow out of the object at the set
    20 deg/s (-sign x 20 deg/s), the integral T tau."""
    now = reading(t=1.0, contact=True, external=external)
    step = free_step(start(), now, PARAMS, T)
    assert step.stage == BACK_OFF
    assert step.state.press_sign == sign
    assert (step.state.since_s, step.state.held_since_s) == (-1.0, 1.0)
    assert np.array_equal(step.state.torque_integral_nm_s, np.zeros(4))
    step = stage_step(FREE, start(), now, PARAMS, T)
    assert step.stage == BACK_OFF
    np.testing.assert_allclose(step.wanted_rad_per_s, [0.0, 0.0, 0.0, -sign * np.radians(20.0)])
    np.testing.assert_allclose(step.state.torque_integral_nm_s, 0.001 * np.asarray(external))


def test_a_touch_with_the_stiffness_known_goes_straight_to_follow():
    """The flag and |F| = 1 N (over 0.2 x 2 N) with a dangerous object's estimate: to follow,
    timed from now, with the class's stiffness 0.3 x (60, 60, 30, 30) a full blend (0.5 s) after
    the probe's end at 0; 0.25 s after it, half-way, the geometric mean of the probe's 5000 and
    the class's: sqrt(5000 x 18) = 300 and sqrt(5000 x 9) = 212.13 Nm/rad. With |F| at 0.3 N the
    flag alone is no touch: free goes on, at the following speed (20 deg/s) since the stiffness
    is known."""
    step = free_step(start(), reading(t=1.0, contact=True, force_n=1.0, estimate=known_estimate()), PARAMS, T)
    assert step.stage == FOLLOW
    assert (step.state.since_s, step.state.follow_start_s) == (1.0, 1.0)
    np.testing.assert_allclose(step.state.stiffness_nm_per_rad, [18.0, 18.0, 9.0, 9.0], rtol=1e-12)
    step = free_step(start(probe_end_s=0.75), reading(t=1.0, contact=True, force_n=1.0, estimate=known_estimate()), PARAMS, T)
    np.testing.assert_allclose(step.state.stiffness_nm_per_rad, [300.0, 300.0, 212.132034, 212.132034], rtol=1e-8)
    step = free_step(start(), reading(t=1.0, contact=True, force_n=0.3, estimate=known_estimate()), PARAMS, T)
    assert step.stage == FREE
    assert np.linalg.norm(step.wanted_rad_per_s) == pytest.approx(np.radians(20.0), rel=1e-12)


def test_back_off_probes_once_the_flag_has_been_down_the_clear_time():
    """The flag drops at 1.0 s (the timer starts then); with back_off_clear_s 0.25 s it is still
    backing off at 1.249 s and probes at 1.25 s, the timer restarted for the probe and the
    impedance the probe's 5000 Nm/rad."""
    params = dataclasses.replace(PARAMS, back_off_clear_s=0.25)
    backing = start(since_s=-1.0, press_sign=-1.0, held_since_s=0.5)
    step = back_off_step(backing, reading(t=1.0), params, T)
    assert (step.stage, step.state.since_s) == (BACK_OFF, 1.0)
    assert back_off_step(step.state, reading(t=1.249), params, T).stage == BACK_OFF
    step = back_off_step(step.state, reading(t=1.25), params, T)
    assert (step.stage, step.state.since_s) == (PROBE, 1.25)
    assert np.array_equal(step.state.stiffness_nm_per_rad, np.full(4, 5000.0))


def test_a_flag_held_the_confirm_time_that_the_elbow_does_not_feel_is_on_the_upper_arm():
    """The flag up since 1.0 s, the shoulder's torque integral 0.048 Nm s (0.3 s of 0.16 Nm): at
    1.3 s (held 0.3 s) it becomes 0.048 + 0.001 x 0.16 = 0.04816 and the elbow's 0 is under 5 % of
    it: blocked. At 1.29 s (not yet 0.3 s) it backs off on; with the elbow's integral at a quarter
    of the shoulder's (a forearm contact) it backs off on at 1.3 s too."""
    held = start(since_s=-1.0, press_sign=-1.0, held_since_s=1.0, torque_integral_nm_s=np.array([0.048, 0.0, 0.0, 0.0]))
    step = back_off_step(held, reading(t=1.3, contact=True, external=(0.16, 0.0, 0.0, 0.0)), PARAMS, T)
    assert step.stage == BLOCKED
    np.testing.assert_allclose(step.state.torque_integral_nm_s, [0.04816, 0.0, 0.0, 0.0], rtol=1e-12)
    assert back_off_step(held, reading(t=1.29, contact=True, external=(0.16, 0.0, 0.0, 0.0)), PARAMS, T).stage == BACK_OFF
    forearm = held.replace(torque_integral_nm_s=np.array([0.048, 0.0, 0.0, 0.012]))
    assert back_off_step(forearm, reading(t=1.3, contact=True, external=(0.16, 0.0, 0.0, 0.04)), PARAMS, T).stage == BACK_OFF


def test_back_off_starts_over_when_the_flag_comes_back():
    """The flag down since 1.1 s comes back at 1.2 s: the timer is up again (-1), the upper arm's
    test counts from 1.2 s, and the integral restarts at this tick's T tau = (0.0001, 0, 0, 0.00002)."""
    broken = start(since_s=1.1, press_sign=-1.0, held_since_s=1.0, torque_integral_nm_s=np.array([0.05, 0.0, 0.0, 0.01]))
    step = back_off_step(broken, reading(t=1.2, contact=True, external=(0.1, 0.0, 0.0, 0.02)), PARAMS, T)
    assert step.stage == BACK_OFF
    assert (step.state.since_s, step.state.held_since_s) == (-1.0, 1.2)
    np.testing.assert_allclose(step.state.torque_integral_nm_s, [0.0001, 0.0, 0.0, 0.00002], rtol=1e-12)


def test_blocked_turns_the_upper_arm_away_then_holds_and_finishes():
    """Blocked with the shoulder's integral positive: the shoulder turns positive at the set
    20 deg/s while the flag is up, and on once it is down (since 2.0 s) at 2.25 s; at 2.5 s,
    past back_off_clear_s (0.3 s), it holds and the task is finished."""
    blocked = start(since_s=-1.0, torque_integral_nm_s=np.array([0.05, 0.0, 0.0, 0.0]))
    turning = [np.radians(20.0), 0.0, 0.0, 0.0]
    step = blocked_step(blocked, reading(t=2.0, contact=True), PARAMS, T)
    assert step.stage == BLOCKED
    np.testing.assert_allclose(step.wanted_rad_per_s, turning)
    cleared = blocked.replace(since_s=2.0)
    step = blocked_step(cleared, reading(t=2.25), PARAMS, T)
    np.testing.assert_allclose(step.wanted_rad_per_s, turning)
    assert not finish_tick(BLOCKED, step, reading(t=2.25), PARAMS, T).finished
    step = blocked_step(cleared, reading(t=2.5), PARAMS, T)
    assert (step.stage, step.state.since_s) == (BLOCKED, 2.0)
    assert np.array_equal(step.wanted_rad_per_s, np.zeros(4))
    assert finish_tick(BLOCKED, step, reading(t=2.5), PARAMS, T).finished


def test_probe_presses_the_elbow_in_then_follows_once_the_estimate_is_done():
    """Probing with the press sign -1: the elbow at -3 deg/s; the estimate done at 6.0 s: to
    follow, the probe's end, the following's start and the stage's timer all 6.0 s."""
    probing = start(since_s=5.0, press_sign=-1.0)
    step = probe_step(probing, reading(t=5.5, contact=True), PARAMS, T)
    assert step.stage == PROBE
    np.testing.assert_allclose(step.wanted_rad_per_s, [0.0, 0.0, 0.0, -np.radians(3.0)])
    step = probe_step(probing, reading(t=6.0, contact=True, estimate=known_estimate()), PARAMS, T)
    assert step.stage == FOLLOW
    assert (step.state.since_s, step.state.probe_end_s, step.state.follow_start_s) == (6.0, 6.0, 6.0)


def test_following_reads_the_force_off_the_elbow():
    """Touching at 0.1 m with the push along the side normal: g = J(0.1)^T n = (-0.25, 0, 0, -0.1),
    and the elbow's -0.2 Nm reads |F| = -0.2 / -0.1 = 2 N (the estimator's 1.5 N is not used);
    the distance and direction are kept, the timer is now."""
    following = start(since_s=2.0, follow_start_s=2.0, probe_end_s=2.0, force_lagged_n=1.5)
    now = reading(t=2.2, contact=True, force_n=1.5, estimate=known_estimate(), external=(-0.5, 0.0, 0.0, -0.2), distance_m=0.1)
    step = follow_step(following, now, PARAMS, T)
    assert step.stage == FOLLOW
    assert step.force_n == pytest.approx(2.0, rel=1e-12)
    assert (step.state.since_s, step.state.distance_m) == (2.2, 0.1)
    np.testing.assert_allclose(step.state.push, SIDE_NORMAL)


@pytest.mark.parametrize("contact, force_n", [(False, 0.0), (True, 0.3)])
def test_follow_ends_after_the_release_time_without_a_touch(contact, force_n):
    """Last touched at 2.0 s; no touch since (the flag down, or up with |F| 0.3 N under 0.2 x 2 N):
    still following at 2.05 s (under release_s, 0.1 s), free at 2.1 s."""
    following = start(since_s=2.0, follow_start_s=1.0, probe_end_s=1.0)
    estimate = known_estimate()
    assert follow_step(following, reading(t=2.05, contact=contact, force_n=force_n, estimate=estimate), PARAMS, T).stage == FOLLOW
    assert follow_step(following, reading(t=2.1, contact=contact, force_n=force_n, estimate=estimate), PARAMS, T).stage == FREE


@pytest.mark.parametrize("stage, reached", [(FREE, True), (FOLLOW, True), (PROBE, False)])
def test_free_or_follow_at_the_target_is_reached(stage, reached):
    """The desired angles 0.005 rad past the target and the link angles 0.005 rad short of it (within
    the 0.01 rad tolerance): reached from free and follow, not from another stage; the link angles
    0.02 rad off: not reached."""
    step = StepResult(stage, start(desired_rad=TARGET + 0.005), np.zeros(4), np.zeros(4), 0.0)
    tick = finish_tick(stage, step, reading(t=5.0, link=TARGET - 0.005), PARAMS, T)
    assert tick.stage == (REACHED if reached else stage)
    far = finish_tick(stage, step, reading(t=5.0, link=TARGET + 0.02), PARAMS, T)
    assert far.stage == stage


def test_the_safety_torque_held_the_safety_time_stops_the_arm():
    """3 Nm at the elbow (over the 2.5 Nm limit) for 20 ticks of 1 ms, the 0.02 s safety time:
    fault on the 20th tick, not before; a spike of 19 ticks followed by one under the limit starts
    the count over, and 19 more do not stop it either."""

    def run(externals, stage=FREE):
        state = start()
        for i, external in enumerate(externals):
            tick = tracker_tick(stage, state, reading(t=1.0 + 0.001 * i, external=external), PARAMS, T)
            stage, state = tick.stage, tick.state
        return stage

    over, under = (0.0, 0.0, 0.0, 3.0), (0.0, 0.0, 0.0, 1.0)
    assert run([over] * 19) == FREE
    assert run([over] * 20) == FAULT
    assert run([over] * 19 + [under] + [over] * 19) == FREE


def test_the_safety_torque_does_not_stop_an_arm_at_its_target():
    """Reached, 3 Nm at the elbow for 30 ticks (past the 0.02 s safety time): still reached."""
    state, stage = start(desired_rad=TARGET.copy()), REACHED
    for i in range(30):
        tick = tracker_tick(stage, state, reading(t=5.0 + 0.001 * i, link=TARGET, external=(0.0, 0.0, 0.0, 3.0)), PARAMS, T)
        stage, state = tick.stage, tick.state
    assert stage == REACHED
    assert state.over_limit_s >= PARAMS.safety_time_s


@pytest.mark.parametrize("stage", [FREE, BACK_OFF, PROBE, FOLLOW, REACHED, BLOCKED])
def test_the_fault_monitors_flag_stops_any_stage(stage):
    """The monitor's flag: fault at once, from every stage, and the task is over."""
    tick = tracker_tick(stage, start(since_s=-1.0, press_sign=-1.0), reading(t=3.0, fault=True), PARAMS, T)
    assert tick.stage == FAULT
    assert tick.finished


def test_the_fault_stage_holds_the_link_angles_of_its_entry_softly():
    """Following at 1 deg/s with a force integral when the monitor's flag rises: the desired
    angles become the link angles of that tick, the stiffness 0.1 x (60, 60, 30, 30) =
    (6, 6, 3, 3) Nm/rad, no rate, no force, the integral gone. The next tick, the flag down and
    the link angles moved on, holds all of it: a fault is not left."""
    link = START + np.radians([1.0, 0.0, 0.0, -2.0])
    following = start(rate_rad_per_s=np.full(4, np.radians(1.0)), force_integral_n_s=0.3, since_s=2.9, probe_end_s=1.0, follow_start_s=1.0)
    now = reading(t=3.0, link=link, contact=True, force_n=2.0, estimate=known_estimate(), fault=True)
    tick = tracker_tick(FOLLOW, following, now, PARAMS, T)
    assert tick.stage == FAULT
    assert np.array_equal(tick.state.desired_rad, link)
    np.testing.assert_allclose(tick.state.stiffness_nm_per_rad, [6.0, 6.0, 3.0, 3.0], rtol=1e-12)
    assert np.array_equal(tick.state.rate_rad_per_s, np.zeros(4))
    assert (tick.force_n, tick.state.force_integral_n_s, tick.following) == (0.0, 0.0, False)
    held = tracker_tick(FAULT, tick.state, reading(t=3.001, link=link + 0.05), PARAMS, T)
    assert held.stage == FAULT
    assert np.array_equal(held.state.desired_rad, link)
    np.testing.assert_allclose(held.state.stiffness_nm_per_rad, [6.0, 6.0, 3.0, 3.0], rtol=1e-12)


def test_a_tick_changes_neither_the_state_nor_the_reading_it_was_given():
    """The stages return new values: the state and reading passed in keep theirs (here through
    a back-off tick, which integrates the torques, and a following one, which lags the push)."""
    backing = start(since_s=-1.0, press_sign=-1.0, held_since_s=1.0, torque_integral_nm_s=np.array([0.01, 0.0, 0.0, 0.0]))
    following = start(since_s=2.0, follow_start_s=1.0, probe_end_s=1.0, push=np.array([0.0, 0.0, 1.0]), distance_m=0.12)
    for stage, state, now in (
        (BACK_OFF, backing, reading(t=1.1, contact=True, external=(0.2, 0.0, 0.0, 0.1))),
        (FOLLOW, following, reading(t=2.1, contact=True, force_n=2.0, estimate=known_estimate(), external=(-0.5, 0.0, 0.0, -0.2))),
    ):
        before = {name: np.copy(value) for name, value in vars(state).items()}
        external = now.external_torque_nm.copy()
        tracker_tick(stage, state, now, PARAMS, T)
        assert all(np.array_equal(vars(state)[name], value) for name, value in before.items())
        assert np.array_equal(now.external_torque_nm, external)


def test_the_stages_import_no_pydrake():
    """The stage machine and the estimator's math are plain Python and numpy."""
    code = "import sys, tactile_drake.control.contour_stages, tactile_drake.perception.contact_estimation; print(sorted(m for m in sys.modules if m.startswith('pydrake')))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]"


def test_a_back_off_that_presses_in_turns_round_once():
    """Backing off at 20 deg/s (its rate 0.349 rad/s at the elbow), the elbow turns out by
    back_off_check_rad (1.5 deg, 0.02618 rad) in 75 ticks. Until then the force's peak is kept
    (0.8 N); past it a force of 1.2 N is over both 0.8 N and the 1 N rise: the press sign turns
    round, from -1 to +1, and the back-off rate with it; the turn counted and the turn's
    measure restarted. A second rise after that turns nothing."""
    rate = np.array([0.0, 0.0, 0.0, np.radians(20.0)])
    state = start(since_s=-1.0, press_sign=-1.0, held_since_s=0.5, rate_rad_per_s=rate)
    for k in range(75):
        step = back_off_step(state, reading(t=1.0 + k * T, contact=True, force_n=0.8), PARAMS, T)
        state = step.state
    assert state.back_off_turned_rad == pytest.approx(75 * T * np.radians(20.0))
    assert state.back_off_turned_rad < PARAMS.back_off_check_rad
    assert (state.press_sign, state.back_off_peak_n) == (-1.0, 0.8)
    step = back_off_step(state, reading(t=1.075, contact=True, force_n=1.2), PARAMS, T)
    assert step.state.back_off_turned_rad == 0.0  # 0.0265 rad turned: past the check, turned round
    assert (step.state.press_sign, step.state.back_off_turns, step.state.back_off_peak_n) == (1.0, 1.0, 1.2)
    assert step.wanted_rad_per_s[3] == pytest.approx(-np.radians(20.0))
    later = step.state.replace(back_off_turned_rad=0.1)
    assert back_off_step(later, reading(t=2.0, contact=True, force_n=5.0), PARAMS, T).state.press_sign == 1.0


def test_a_back_off_that_relieves_the_contact_keeps_its_way():
    """An impact's force peaks early (3 N within the first 1.5 deg) and falls after: past the
    check a force of 2 N is under the peak, the way is kept."""
    rate = np.array([0.0, 0.0, 0.0, np.radians(20.0)])
    state = start(since_s=-1.0, press_sign=-1.0, held_since_s=0.5, rate_rad_per_s=rate)
    state = back_off_step(state, reading(t=1.0, contact=True, force_n=3.0), PARAMS, T).state
    state = state.replace(back_off_turned_rad=0.03)
    step = back_off_step(state, reading(t=1.2, contact=True, force_n=2.0), PARAMS, T)
    assert (step.state.press_sign, step.state.back_off_turns) == (-1.0, 0.0)


@pytest.mark.parametrize("force_n, stiffness_n_per_m, gathered", [
    (2.3, 3000.0, True),  # within 20 % of the set 2 N
    (1.4, 3000.0, False),  # 30 % under it, and 0.2 mm less indentation (0.6 N / 3000 N/m)
    (1.4, 100000.0, True),  # 30 % under, but 0.006 mm less indentation: under 0.1 mm
    (0.9, 100000.0, False),  # under half the set force: its direction is too uncertain
])
def test_points_are_gathered_where_the_indentation_is_near_the_set_forces(force_n, stiffness_n_per_m, gathered):
    """Following in contact, the estimate's law linear (F / k_o): a line is gathered where |F| is
    within 20 % of the set 2 N or, from half of it on, its indentation within 0.1 mm of 2 N's."""
    step = StepResult(FOLLOW, start(), np.zeros(4), np.zeros(4), force_n)
    tick = finish_tick(FOLLOW, step, reading(contact=True, force_n=force_n, estimate=known_estimate(object_stiffness_n_per_m=stiffness_n_per_m)), PARAMS, T)
    assert tick.following == gathered


def test_spikes_of_force_in_free_space_do_not_hold_the_following():
    """Last touched at 2.0 s, the lagged |F| down to 0.1 N: a single sample reading 5 N (the arm's
    ringing, not a contact) moves the lag (0.1 s at 1 ms) by a hundredth, to 0.149 N, under the
    release fraction's 0.4 N: no touch, and at 2.1 s the arm is free. A steady 2 N touch keeps
    the lag at 2 N, and following."""
    following = start(since_s=2.0, follow_start_s=1.0, probe_end_s=1.0, force_lagged_n=0.1)
    step = follow_step(following, reading(t=2.1, contact=True, force_n=5.0, estimate=known_estimate()), PARAMS, T)
    assert step.state.force_lagged_n == pytest.approx(0.1 + 0.01 * 4.9)
    assert step.stage == FREE
    steady = start(since_s=2.0, follow_start_s=1.0, probe_end_s=1.0, force_lagged_n=2.0)
    step = follow_step(steady, reading(t=2.1, contact=True, force_n=2.0, estimate=known_estimate()), PARAMS, T)
    assert step.stage == FOLLOW and step.state.since_s == 2.1


def test_a_faint_contact_keeps_its_place():
    """Following with the object on the far side (push -n: g = J(0.1)^T (-n) = (0.25, 0, 0, 0.1),
    and the target's way, (-10, 0, 0, 20) deg, presses into it: the force loop holds). The torques
    of 0.2 N at the kept 0.1 m, (0.05, 0, 0, 0.02) Nm, are a few times the sensors' noise; the
    estimator reads them as 1.2 N at 0.03 m. The place is judged by |F| read at the kept place,
    0.02 / 0.1 = 0.2 N, under the release fraction's 0.4 N: the place and direction are kept."""
    following = start(since_s=2.0, follow_start_s=1.9, probe_end_s=1.9, force_lagged_n=2.0, distance_m=0.1, push=-SIDE_NORMAL)
    now = reading(t=2.01, contact=True, force_n=1.2, distance_m=0.03, push=-SIDE_NORMAL, estimate=known_estimate(), external=(0.05, 0.0, 0.0, 0.02))
    step = follow_step(following, now, PARAMS, T)
    assert step.stage == FOLLOW
    assert step.state.distance_m == 0.1
    np.testing.assert_allclose(step.state.push, -SIDE_NORMAL)
    assert step.force_n == pytest.approx(0.2, rel=1e-12)
    assert step.state.holding == 1.0


def test_an_outline_that_leads_away_from_the_target_ends_led_away():
    """Following in touch, the nearest the desired angles came to the target 0.1 rad: with them
    now 0.1 + 0.3 rad from it (under 0.1 + 20 degrees), still following, the nearest kept; at
    0.1 + 0.4 rad (over), led_away, which holds (no rate) and ends the task."""
    from tactile_drake.control.contour_state import LED_AWAY, task_finished

    away = TARGET + np.array([0.0, 0.0, 0.0, 1.0])
    for distance_rad, stage in ((0.4, FOLLOW), (0.5, LED_AWAY)):
        following = start(since_s=2.0, follow_start_s=1.0, probe_end_s=1.0, force_lagged_n=2.0, closest_to_target_rad=0.1)
        following = following.replace(desired_rad=TARGET + distance_rad * (away - TARGET))
        step = follow_step(following, reading(t=2.01, contact=True, force_n=2.0, estimate=known_estimate(), external=(-0.5, 0.0, 0.0, -0.2)), PARAMS, T)
        assert step.stage == stage
        if stage == FOLLOW:
            assert step.state.closest_to_target_rad == pytest.approx(0.1)
    assert np.all(step.wanted_rad_per_s == 0.0)
    tick = tracker_tick(LED_AWAY, step.state, reading(t=2.02, contact=True, force_n=2.0, estimate=known_estimate()), PARAMS, T)
    assert tick.stage == LED_AWAY and tick.finished and task_finished(LED_AWAY, 2.0, 2.02, PARAMS.back_off_clear_s)


def test_the_estimator_measures_once_the_probe_has_settled():
    """Probing at -3 deg/s (the press sign -1): the desired
    rate still +11.7 deg/s, the back-off's way out, or -2 deg/s (1 deg/s off, over the tenth of
    the probe speed): no measuring (the turn's inertial torques read as external); at -2.9 deg/s
    (within 0.3 deg/s of it), measuring."""
    for rate_deg_per_s, measuring in ((11.7, False), (-2.0, False), (-2.9, True)):
        probing = start(since_s=5.0, press_sign=-1.0, rate_rad_per_s=np.radians([0.0, 0.0, 0.0, rate_deg_per_s]))
        tick = tracker_tick(PROBE, probing, reading(t=5.2, contact=True), PARAMS, T)
        assert tick.stage == PROBE
        assert tick.measure is measuring
