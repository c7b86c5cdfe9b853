"""Stiffness by pressing on any arm: the math (`perception.press_stiffness`) against hand-worked
numbers, the press's phases (`control.press_back`) tick by tick, and the Panda pressing three
held bodies end to end (`panda_stiffness_press.yaml`) against the plant's own stiffness."""

import numpy as np
import pytest

from tactile_drake.control.press_back import DONE, LEVEL_0, LEVEL_1, RAMP_IN, RAMP_OUT, SETTLE, WAIT, PressBackParams, PressState, press_step, pressed_m, ramp_fraction
from tactile_drake.perception.press_stiffness import arm_stiffness_at_point_n_per_m, normal_force_n, point_jacobian, press_direction_rad, press_stiffness

from conftest import ROOT


def test_the_point_jacobian_is_the_origin_s_plus_omega_cross_r():
    # a link turning about z through the world's origin: its point at (1, 0, 0) moves along +y
    J = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
    assert point_jacobian((np.eye(3), np.zeros(3), J), [1.0, 0.0, 0.0]) == pytest.approx(np.array([[0.0], [1.0], [0.0]]))


def test_the_press_direction_moves_the_point_one_metre_along_the_normal():
    J = np.array([[1.0, 0.0], [0.0, 2.0], [0.0, 0.0]])
    assert press_direction_rad(J, [0.0, 3.0, 0.0]) == pytest.approx([0.0, 0.5])
    # along a normal the joints cannot move the point: no motion
    assert press_direction_rad(J, [0.0, 0.0, 1.0]) == pytest.approx([0.0, 0.0])


def test_the_normal_force_and_its_noise():
    # tau = J^T F with J = I: F = (0, -5, 0) on the arm presses it in along -y, n = +y
    force, sigma = normal_force_n(np.eye(3), [0.0, 1.0, 0.0], [0.0, -5.0, 0.0], [0.02, 0.02, 0.02])
    assert force == pytest.approx(5.0) and sigma == pytest.approx(0.02)


def test_the_arm_stiffness_at_a_point():
    # one joint 0.5 m from the point, 600 N m/rad: k_r = 600 / 0.5^2
    assert arm_stiffness_at_point_n_per_m(np.array([[0.0], [0.5], [0.0]]), [0.0, 1.0, 0.0], [600.0]) == pytest.approx(2400.0)


def _press(k_object, commanded=0.004, lever=0.5, K=600.0, angle_sigma=1.2e-5 / np.sqrt(12.0)):
    """The docstring's hand-worked press: the point moves dx = commanded k_r / (k_r + k_o)."""
    k_r = K / lever**2
    dx = commanded * k_r / (k_r + k_object)
    dF = k_object * dx
    J = np.array([[0.0], [lever], [0.0]])
    return press_stiffness(J, [0.0, 1.0, 0.0], [dx / lever], [-lever * dF], commanded, [0.005], [angle_sigma], 150, [K])


def test_a_press_measures_the_object_from_the_encoders_and_from_the_command():
    r = _press(1000.0)
    assert r["delta_x_m"] == pytest.approx(0.004 * 2400 / 3400) and r["delta_force_n"] == pytest.approx(1000 * 0.004 * 2400 / 3400)
    assert r["stiffness_n_per_m"] == pytest.approx(1000.0) and not r["stiffness_lower_bound"]
    assert r["arm_stiffness_n_per_m"] == pytest.approx(2400.0)
    assert r["total_stiffness_n_per_m"] == pytest.approx(1000 * 2400 / 3400)
    assert r["stiffness_combined_n_per_m"] == pytest.approx(1000.0) and not r["stiffness_combined_lower_bound"]


def test_an_object_too_stiff_to_resolve_is_a_lower_bound_below_it():
    # 1 MN/m: the point moves 9.6 um, the encoders' step at 0.5 m is 6 um
    r = _press(1.0e6)
    assert r["stiffness_lower_bound"] and r["stiffness_n_per_m"] < 1.0e6
    assert r["stiffness_combined_lower_bound"] and r["stiffness_combined_n_per_m"] < 1.0e6


def test_the_press_s_phases_tick_by_tick():
    p = PressBackParams(press_m=0.004, settle_s=0.25, measure_s=0.15, ramp_s=0.2)
    s = PressState()
    point, normal = (0.1, 0.2, 0.3), (1.0, 0.0, 0.0)
    s = press_step(s, 1.0, True, True, 6, point, normal, p)
    assert s.phase == WAIT and s.located and s.since_s == 1.0
    s = press_step(s, 1.1, False, True, 6, point, normal, p)  # a break: the settling starts again
    assert s.phase == WAIT and not s.located
    s = press_step(s, 1.2, True, True, 6, point, normal, p)
    s = press_step(s, 1.44, True, True, 6, point, normal, p)
    assert s.phase == WAIT
    s = press_step(s, 1.45, True, True, 6, point, normal, p)
    assert (s.phase, s.link, s.point_W, s.normal_W) == (LEVEL_0, 6, point, normal)
    assert pressed_m(s, 1.5, p) == 0.0
    for t, phase in ((1.601, RAMP_IN), (1.802, SETTLE), (2.053, LEVEL_1), (2.204, RAMP_OUT), (2.405, DONE)):
        s = press_step(s, t, True, True, 6, point, normal, p)
        assert s.phase == phase
    # the ramps: smooth, half way at half time
    assert ramp_fraction(0.1, 0.2) == pytest.approx(0.5) and ramp_fraction(0.0, 0.2) == 0.0 and ramp_fraction(0.3, 0.2) == 1.0
    assert pressed_m(PressState(RAMP_IN, 1.6), 1.7, p) == pytest.approx(0.002)
    assert pressed_m(PressState(LEVEL_1, 2.05), 2.1, p) == pytest.approx(0.004)
    assert pressed_m(PressState(RAMP_OUT, 2.2), 2.3, p) == pytest.approx(0.002)
    # done until the flag has been down settle_s, then wait for the next contact
    s = press_step(s, 2.5, True, True, 6, point, normal, p)
    assert s.phase == DONE
    s = press_step(s, 2.6, False, False, -1, point, normal, p)
    s = press_step(s, 2.86, False, False, -1, point, normal, p)
    assert s == PressState()


def test_the_panda_measures_three_held_bodies_by_pressing(tmp_path):
    """Three pushing bodies held against the hand's link (300, 3000 and 9000 N/m position loops,
    a rubber sphere each): the arm locates each contact (its point fixed, within 1 cm) and
    presses 4 mm back along the torques' normal. Measured: +3.9, +4.0 and -3.2 % against the
    plant's stiffness over the same two levels (315, 1515 and 2570 N/m: the sphere in series with
    the loop), the points 2.7-7.5 mm off."""
    from tactile_drake.runs.runner import run
    from tactile_drake.tasks.scenario_file import load_scenario

    summary = run(load_scenario(ROOT / "examples" / "scenarios" / "panda_stiffness_press.yaml"), tmp_path, progress=False, plots=False).summary
    assert summary["contact_isolation_success"] and summary["false_alarm_times_s"] == []
    for push in summary["pushes"]:
        assert push["pressed"] and not push["point_ambiguous"] and push["point_error_m"] <= 0.01
        assert push["stiffness_true_n_per_m"] is not None and not push["stiffness_lower_bound"]
        assert abs(push["stiffness_relative_error"]) <= 0.10, push
