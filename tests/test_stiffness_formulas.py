"""Seed 000 eqs. (2)-(6) against the seed's own worked numbers (Tables I and II)."""

import numpy as np
import pytest

from tactile_drake.perception.stiffness import (
    compliance_relative_sigma,
    object_stiffness_or_bound,
    torque_sigma_nm,
    contact_angle_rad,
    contact_radius_m,
    normal_deformation_m,
    object_stiffness_n_per_m,
    total_stiffness_n_per_m,
)

H = 0.0303  # the seed's r = 0.1776 m at P_C = 0.175 m: h = sqrt(0.1776^2 - 0.175^2)


def test_seed_worked_k_r():
    # eq. (2)-(3) inputs as printed: r = 0.1776 m, cos(phi) = 0.986
    assert contact_radius_m(0.175, H) == pytest.approx(0.1776, abs=1e-4)
    assert np.cos(contact_angle_rad(0.175, H)) == pytest.approx(0.986, abs=1e-3)
    assert normal_deformation_m(2.758e-4, 0.175, H) == pytest.approx(0.175 * 2.758e-4, rel=1e-12)
    assert total_stiffness_n_per_m(0.0293, 2.758e-4, 0.175, H) == pytest.approx(3468.6, rel=1e-4)


@pytest.mark.parametrize(
    "d_theta, d_tau, k_i, k_o",
    [  # Table I (d_theta 1e-4 rad, d_tau 1e-2 Nm) and Table II
        (39.53e-4, 2.98e-2, 260.84, 282.04),
        (10.82e-4, 3.0e-2, 959.3, 1325.92),
        (4.12e-4, 2.79e-2, 2343.78, 7223.94),
    ],
)
def test_tables_i_and_ii(d_theta, d_tau, k_i, k_o):
    k = total_stiffness_n_per_m(d_tau, d_theta, 0.170, H)
    assert k == pytest.approx(k_i, rel=2e-3)
    assert object_stiffness_n_per_m(k_i, 3468.6) == pytest.approx(k_o, rel=1e-3)


def test_rigid_object_is_infinite():
    assert np.isinf(object_stiffness_n_per_m(3468.6, 3468.6))
    assert np.isinf(object_stiffness_n_per_m(4000.0, 3468.6))


def test_wood_row_of_table_i_disagrees_with_table_ii():
    """Table I's wood row (3.84e-4 rad, 2.92e-2 Nm) gives k_i = 2631 N/m, not Table II's 2469.04;
    Table II's k_i and k_o agree with each other through eq. (6), so the OCR'd Table I is off
    (d_theta = 4.09e-4 rad would fit)."""
    assert total_stiffness_n_per_m(2.92e-2, 3.84e-4, 0.170, H) == pytest.approx(2631.2, rel=1e-3)
    assert total_stiffness_n_per_m(2.92e-2, 4.092e-4, 0.170, H) == pytest.approx(2469.04, rel=1e-3)
    assert object_stiffness_n_per_m(2469.04, 3468.6) == pytest.approx(8562.90, rel=1e-3)


def test_contact_law_fit_recovers_a_stiffening_contact():
    """F = c delta^1.7 with 2 N at 10 mm, pressed through a lever of 0.1 m by an arm of 1000 N/m
    (theta = theta_0 + (delta + F / k_r) / lever), with 20 urad of angle noise: the fit gives
    n = 1.70 and the indentation at 2 N within 0.1 mm, where F / k_secant (1-3 N) is 4 mm off."""
    from tactile_drake.perception.stiffness import fit_contact_law, indentation_m

    c, n, lever, k_r = 2.0 / 0.01**1.7, 1.7, 0.1, 1000.0
    force = np.linspace(0.05, 3.0, 300)
    delta = (force / c) ** (1.0 / n)
    theta = -0.3 - (delta + force / k_r) / lever + 2e-5 * np.random.default_rng(0).standard_normal(300)
    fitted_c, fitted_n = fit_contact_law(theta, force, lever, k_r)
    assert fitted_n == pytest.approx(1.7, abs=0.02)
    assert indentation_m(2.0, fitted_c, fitted_n) == pytest.approx(0.01, abs=1e-4)
    secant = 2.0 / (((3.0 / c) ** (1 / n)) - ((1.0 / c) ** (1 / n)))
    assert abs(2.0 / secant - 0.01) > 0.003
    assert fit_contact_law(theta[:5], force[:5], lever, k_r) is None


def test_law_through_the_secant():
    """n = 1: c is k_o itself; n = 2 with k_o = 200 N/m: delta(3) - delta(1) = 0.01 m with
    delta = sqrt(F / c), so sqrt(c) = (sqrt(3) - 1) / 0.01 and delta(2 N) = 19.3 mm (3.86 / k_o)."""
    from tactile_drake.perception.stiffness import indentation_m, law_through_secant

    assert law_through_secant(500.0, 1.0) == pytest.approx(500.0)
    c = law_through_secant(200.0, 2.0)
    assert c == pytest.approx(((np.sqrt(3.0) - 1.0) / 0.01) ** 2)
    assert indentation_m(3.0, c, 2.0) - indentation_m(1.0, c, 2.0) == pytest.approx(0.01)
    assert indentation_m(2.0, c, 2.0) == pytest.approx(0.0193, abs=1e-4)


def test_torque_sigma_and_compliance_resolution_hand_worked():
    """The elbow's sensor (FS 4.5 Nm, noise 0.05 % FS, 12 bits): sqrt(0.00225^2 + (9 / 4096)^2
    / 12) = 0.002338 Nm; over d_tau = 0.24 Nm with 120 samples a level, sqrt(2) 0.002338 /
    (0.24 sqrt(120)) = 0.1258 %."""
    sigma = torque_sigma_nm(4.5, 0.0005, 12)
    assert sigma == pytest.approx(0.002338, abs=1e-6)
    assert compliance_relative_sigma(0.24, sigma, 120) == pytest.approx(0.001258, abs=1e-6)
    assert torque_sigma_nm(4.5, 0.0005, 0) == pytest.approx(0.00225)


def test_object_stiffness_measured_inside_the_range_and_bounded_beyond():
    """k_r = 1100 N/m to 1.5 %, k_i to 0.13 %. A 2000 N/m object: k_i = 1 / (1/1100 + 1/2000) =
    709.7 N/m, c_o = 5e-4 m/N against sigma = hypot(0.0013 / 709.7, 0.015 / 1100) = 1.376e-5:
    2.75 % < 5 %, measured as 2000. A 20 kN/m object: k_i = 1042.7, c_o = 5e-5, sigma = 1.37e-5
    (27 %): a lower bound 1 / (5e-5 + 2.74e-5) = 12.9 kN/m, below the truth. A k_i above k_r
    (rigid, read with noise): the bound 1 / (2 sigma) = 36.4 kN/m."""
    k_i = 1.0 / (1.0 / 1100 + 1.0 / 2000)
    k_o, bound = object_stiffness_or_bound(k_i, 1100.0, 0.0013, 0.015)
    assert not bound and k_o == pytest.approx(2000.0, rel=1e-9)
    k_i = 1.0 / (1.0 / 1100 + 1.0 / 20000)
    k_o, bound = object_stiffness_or_bound(k_i, 1100.0, 0.0013, 0.015)
    sigma = np.hypot(0.0013 / k_i, 0.015 / 1100)
    assert bound and k_o == pytest.approx(1.0 / (5e-5 + 2 * sigma), rel=1e-9)
    assert k_o == pytest.approx(12.9e3, rel=0.01) and k_o < 20000.0
    k_o, bound = object_stiffness_or_bound(1120.0, 1100.0, 0.0013, 0.015)
    assert bound and k_o == pytest.approx(1.0 / (2 * np.hypot(0.0013 / 1120, 0.015 / 1100)), rel=1e-9)
