"""The contour-following formulas (tactile_drake.control.contour_following) against hand-worked numbers."""

import numpy as np
import pytest

from tactile_drake.control.contour_following import (
    along_surface_rate,
    contact_normal_in_joint_space,
    force_correction_rate,
    force_from_joint_torque_n,
    low_pass_direction,
    planar_inverse_kinematics,
    on_upper_arm,
    press_sign,
    series_contact_stiffness_n_per_m,
    tangential_rate,
    toward_target_rate,
)


def test_toward_target_rate_has_the_speed_and_eases_into_the_target():
    rate = toward_target_rate([0.0, 0.0], [0.3, 0.4], 0.2)
    np.testing.assert_allclose(rate, [0.12, 0.16])  # 0.2 along (0.6, 0.8)
    # 0.01 rad away, inside the 0.05 rad slow-down: a fifth of the speed
    np.testing.assert_allclose(toward_target_rate([0.0], [0.01], 0.2), [0.04])
    np.testing.assert_allclose(toward_target_rate([1.0], [1.0], 0.2), [0.0])


def test_contact_normal_is_the_torque_per_newton():
    """A planar two-link arm, contact on link 2 at (1, 1) with the push along +y from the
    shoulder frame: J^T n is the y-row of the Jacobian."""
    J = np.array([[-1.0, -0.5], [1.5, 0.5]])
    np.testing.assert_allclose(contact_normal_in_joint_space(J, [0.0, 1.0]), [1.5, 0.5])


def test_tangential_rate_removes_the_part_into_the_object_and_keeps_the_speed():
    g = np.array([1.0, 0.0])  # +x moves away from the object
    into = np.array([-0.3, 0.4])
    along = tangential_rate(into, g)
    np.testing.assert_allclose(along, [0.0, 0.5])  # the y part, scaled back to |rate| = 0.5
    leaving = np.array([0.3, 0.4])
    np.testing.assert_allclose(tangential_rate(leaving, g), leaving)
    np.testing.assert_allclose(tangential_rate([-1.0, 0.0], g), [0.0, 0.0])  # straight into it: stuck



def test_a_heading_keeps_the_direction_of_travel_where_the_projection_turns_round():
    """The target straight through the object, or a little to the other side: without a heading
    the arm would stop, or turn back; with one moving along -y it goes on along -y at full speed."""
    g = np.array([1.0, 0.0])
    heading = np.array([0.05, -0.2])  # its part along the outline is -y
    np.testing.assert_allclose(tangential_rate([-1.0, 0.0], g, heading), [0.0, -1.0])
    np.testing.assert_allclose(tangential_rate([-0.3, 0.4], g, heading), [0.0, -0.5])
    # a heading that agrees with the projection changes nothing
    np.testing.assert_allclose(tangential_rate([-0.3, -0.4], g, heading), [0.0, -0.5])
    # nor does one across the outline only (no direction of travel along it yet)
    np.testing.assert_allclose(tangential_rate([-0.3, 0.4], g, [0.2, 0.0]), [0.0, 0.5])
    # a rate that leaves the object is kept, whatever the heading
    np.testing.assert_allclose(tangential_rate([0.3, 0.4], g, heading), [0.3, 0.4])

def test_along_surface_rate_has_no_part_along_the_normal_either_way():
    """Hand-worked: [1, 0] less its part along g = [3, 4] is [16, -12] / 25, of speed 0.8, scaled
    back to 1: [0.8, -0.6]. A rate that leaves the object loses its part too (the slide stays on
    the surface, unlike `tangential_rate`)."""
    g = np.array([3.0, 4.0])
    np.testing.assert_allclose(along_surface_rate([1.0, 0.0], g), [0.8, -0.6])
    np.testing.assert_allclose(along_surface_rate([-1.0, 0.0], g), [-0.8, 0.6])
    assert along_surface_rate([2.0, 1.0], g) @ g == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(along_surface_rate([0.3, 0.4], g), [0.0, 0.0])  # straight along g
    np.testing.assert_allclose(along_surface_rate([1.0, 0.0], [0.0, 0.0]), [1.0, 0.0])


def test_press_sign_reads_the_side_off_the_joint_that_feels_most():
    """Hand-worked, in the plane: at mid-forearm (d = 0.12 m, L_1 = 0.308 m, theta_4 = 33 deg)
    g = (d + L_1 cos theta_4, 0, 0, d) = (0.378, 0, 0, 0.12). A first touch near the elbow: the
    shoulder reads 0.046 Nm, the elbow -0.008 Nm (its noise). tau . g = 0.0164 > 0: the object
    pushes along +n, and the elbow presses with -1. The elbow's sign alone would say +1."""
    g = np.array([0.12 + 0.308 * np.cos(np.radians(33.0)), 0.0, 0.0, 0.12])
    np.testing.assert_allclose(g[0], 0.378, atol=5e-4)
    assert press_sign([0.046, 0.0, 0.0, -0.008], g, 3) == -1.0
    assert press_sign([-0.378, 0.0, 0.0, -0.12], g, 3) == 1.0  # a push from the other side
    assert press_sign(np.zeros(4), g, 3) == 1.0  # nothing felt: a defined default


def test_on_upper_arm_reads_the_elbows_share_of_the_torque():
    """Hand-worked: 1 N square to the forearm at d = 0.1 m, theta_4 = 30 deg: tau_1 = 0.1 + 0.308
    cos 30 deg = 0.367 Nm, tau_4 = 0.1 Nm, a share of 0.27: the forearm. The upper-arm log of
    tests/test_avoidance: the shoulder 0.16 Nm, the elbow its noise, 0.004 Nm: the upper arm."""
    tau_1 = 0.1 + 0.308 * np.cos(np.radians(30.0))
    assert tau_1 == pytest.approx(0.367, abs=5e-4)
    assert not on_upper_arm(0.1, tau_1, 0.05)
    assert on_upper_arm(0.004, 0.16, 0.05)
    assert not on_upper_arm(0.0, 0.0, 0.05)  # nothing felt: no claim


def test_series_stiffness_of_object_and_joint_impedance():
    """g = (0.3, 0.1) m, K = (60, 20) Nm/rad: the arm's compliance is 0.09/60 + 0.01/20 = 0.002
    m/N (500 N/m); in series with a 500 N/m object, 250 N/m; a rigid one leaves the arm's 500."""
    g = [0.3, 0.1]
    assert series_contact_stiffness_n_per_m(500.0, g, [60.0, 20.0]) == pytest.approx(250.0)
    assert series_contact_stiffness_n_per_m(np.inf, g, [60.0, 20.0]) == pytest.approx(500.0)


def test_force_correction_settles_with_the_time_constant():
    """F = 3 N against a set 2 N, k = 250 N/m, |g| = 0.5 m, time constant 0.2 s: the rate along
    g/|g| is 1 / (0.2 * 250 * 0.5) = 0.04 rad/s, moving away from the object (+g)."""
    g = np.array([0.3, 0.4])
    rate = force_correction_rate(3.0, 2.0, g, 250.0, 0.2, 1.0)
    np.testing.assert_allclose(rate, 0.04 * g / 0.5)
    # and the loop it closes: dF/dt = -k |g| r = -250 * 0.5 * 0.04 = -5 N/s = -(F - F_set) / 0.2
    assert -250.0 * 0.5 * np.linalg.norm(rate) == pytest.approx(-(3.0 - 2.0) / 0.2)
    np.testing.assert_allclose(np.linalg.norm(force_correction_rate(30.0, 2.0, g, 250.0, 0.2, 0.1)), 0.1)


def test_force_loop_integral_takes_out_a_steady_drift():
    """With the integral of the error, the rate is (e + I / (4 T)) / (T k |g|): e = 0, I = 0.4 N s,
    T = 0.2 s, k = 250 N/m, |g| = 0.5 m gives 0.5 / 25 = 0.02 rad/s. Simulated against a drift
    into the object of 5 N/s, the force settles on the set value (a proportional loop alone
    would stand off by drift * T = 1 N)."""
    g = np.array([0.3, 0.4])
    np.testing.assert_allclose(np.linalg.norm(force_correction_rate(2.0, 2.0, g, 250.0, 0.2, 1.0, 0.4)), 0.02)
    dt, force, integral = 0.001, 2.0, 0.0
    for _ in range(5000):  # 5 s, 25 time constants
        rate = force_correction_rate(force, 2.0, g, 250.0, 0.2, 1.0, integral) @ g / np.linalg.norm(g)
        force += dt * (5.0 - 250.0 * 0.5 * rate)
        integral += dt * (force - 2.0)
    assert force == pytest.approx(2.0, abs=1e-3)


def test_low_pass_direction_moves_a_fraction_of_the_way_and_stays_unit():
    """From +x toward +z with a fraction 0.1: (0.9, 0, 0.1) normalised."""
    step = low_pass_direction([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1)
    np.testing.assert_allclose(step, np.array([0.9, 0.0, 0.1]) / np.hypot(0.9, 0.1))
    np.testing.assert_allclose(low_pass_direction([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 5.0), [0.0, 0.0, 1.0])


def test_force_from_the_elbow_torque():
    assert force_from_joint_torque_n([0.5, 0.0, 0.0, 0.24], [0.3, 0.0, 0.0, 0.12], 3) == pytest.approx(2.0)
    assert force_from_joint_torque_n([0.5, 0.0, 0.0, 0.001], [0.3, 0.0, 0.0, 0.01], 3) is None


def test_planar_inverse_kinematics_inverts_the_seed_kinematics():
    """Seed eqs. 7-8 with theta_2 = theta_3 = 0: tip = L1 (s1, -c1) + L2 (sin(t1 + t4), -cos(t1 + t4))."""
    L1, L2 = 0.308, 0.241
    for t1, t4 in ((0.3, 0.9), (1.0, 0.2), (-0.2, 1.5)):
        x = L1 * np.sin(t1) + L2 * np.sin(t1 + t4)
        z = -L1 * np.cos(t1) - L2 * np.cos(t1 + t4)
        np.testing.assert_allclose(planar_inverse_kinematics(x, z, L1, L2), (t1, t4), atol=1e-12)
    # straight down, fully stretched
    np.testing.assert_allclose(planar_inverse_kinematics(0.0, -(L1 + L2), L1, L2), (0.0, 0.0), atol=1e-7)
    with pytest.raises(ValueError, match="out of reach"):
        planar_inverse_kinematics(0.6, 0.0, L1, L2)

