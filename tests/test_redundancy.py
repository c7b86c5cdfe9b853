"""Seed 002's formulas (tactile_drake/control/redundancy.py, control/extended_impedance_law.py,
control/trajectories.py) against hand-worked numbers, finite differences and the controller's
model plant of the planar3 arm."""

import numpy as np
import pytest

from tactile_drake.arms.planar3 import PLANAR3_LINK_LENGTHS_M, planar3_tip_m, planar_jacobian_from_lengths
from tactile_drake.control.extended_impedance_law import (
    extended_impedance_torque,
    idic_torque,
    static_contact_force_n,
)
from tactile_drake.control.redundancy import (
    desired_null_acceleration,
    desired_null_velocity,
    extended_inertia,
    extended_jacobian,
    extended_jacobian_inverse,
    inertial_coupling,
    manipulability,
    manipulability_gradient,
    manipulability_gradient_rate,
    null_jacobian,
    null_jacobian_rate,
    null_space_basis,
    null_space_basis_rate,
    null_space_climb,
    planar_jacobian_derivatives,
    task_inertia,
    weighted_pseudo_inverse,
)
from tactile_drake.control.rigid_arm_model import PlanarArmModel
from tactile_drake.control.trajectories import CircleThenDwell, quintic_time_scaling

# The hand-worked pose: q = (0, 90, 0) degrees. The joints sit at (0, 0), (0.4, 0), (0.4, 0.35)
# and the tip at (0.4, 0.6); column i of J is the 90-degree turn of (tip - joint i):
# (-0.6, 0.4), (-0.6, 0), (-0.25, 0).
Q_HAND = np.array([0.0, np.pi / 2, 0.0])
J_HAND = np.array([[-0.6, -0.6, -0.25], [0.4, 0.0, 0.0]])
# A made-up symmetric positive definite inertia (kg m^2) for the formula tests.
H_TEST = np.array([[4.0, 1.2, 0.3], [1.2, 1.5, 0.25], [0.3, 0.25, 0.2]])
rng = np.random.default_rng(7)


@pytest.fixture(scope="module")
def model():
    return PlanarArmModel("planar3")


def jacobian_from_lengths(q):
    """J of the 3-link arm from the lengths alone (`planar3.planar_jacobian_from_lengths`)."""
    return planar_jacobian_from_lengths(q, PLANAR3_LINK_LENGTHS_M)


def test_the_plant_is_the_planar_arm_of_the_stated_lengths(model):
    terms = model.terms(Q_HAND, np.zeros(3))
    np.testing.assert_allclose(terms.tip_m, [0.4, 0.6], atol=1e-12)
    np.testing.assert_allclose(terms.J, J_HAND, atol=1e-12)
    q = rng.uniform(-2, 2, 3)
    np.testing.assert_allclose(model.terms(q, np.zeros(3)).tip_m, planar3_tip_m(q), atol=1e-12)
    np.testing.assert_allclose(model.terms(q, np.zeros(3)).J, jacobian_from_lengths(q), atol=1e-12)
    eps = 1e-7
    numeric = np.stack([(planar3_tip_m(q + e) - planar3_tip_m(q - e)) / (2 * eps) for e in np.eye(3) * eps], axis=1)
    np.testing.assert_allclose(jacobian_from_lengths(q), numeric, atol=1e-7)
    assert PLANAR3_LINK_LENGTHS_M.sum() == pytest.approx(1.0)


def test_hand_worked_pose():
    """J J^T = [[0.7825, -0.24], [-0.24, 0.16]], det 0.0676, m = 0.26. The rows' cross product is
    (0, -0.1, 0.24), of length 0.26 = m, so V = (0, -5, 12) / 13. J^+ = J^T (J J^T)^-1 =
    [[0, 2.5], [-240, -360] / 169, [-100, -150] / 169]."""
    assert manipulability(J_HAND) == pytest.approx(0.26, abs=1e-15)
    np.testing.assert_allclose(null_space_basis(J_HAND)[:, 0], np.array([0.0, -5.0, 12.0]) / 13.0, atol=1e-15)
    expected = np.array([[0.0, 2.5], [-240 / 169, -360 / 169], [-100 / 169, -150 / 169]])
    np.testing.assert_allclose(weighted_pseudo_inverse(J_HAND, np.eye(3)), expected, atol=1e-14)


def test_pseudo_inverse_null_space_and_extended_jacobian():
    for _ in range(5):
        J = rng.normal(size=(2, 3))
        for W in (np.eye(3), H_TEST, np.diag([1.0, 3.0, 0.5])):
            J_W = weighted_pseudo_inverse(J, W)
            np.testing.assert_allclose(J @ J_W, np.eye(2), atol=1e-12)
            V = null_space_basis(J)
            np.testing.assert_allclose(J @ V, 0.0, atol=1e-14)
            assert np.linalg.norm(V) == pytest.approx(1.0)
            J_N = null_jacobian(V, W)
            J_E = extended_jacobian(J, J_N)
            np.testing.assert_allclose(np.linalg.inv(J_E), extended_jacobian_inverse(J, V, W), atol=1e-10)
            # The minimum W-norm solution: any null-space addition costs W-norm.
            x_dot = rng.normal(size=2)
            q_dot = J_W @ x_dot
            assert (q_dot + 0.1 * V[:, 0]) @ W @ (q_dot + 0.1 * V[:, 0]) > q_dot @ W @ q_dot


def test_lambda_e_is_block_diagonal_for_w_equal_h_only(model):
    for q in (np.array([-1.615, 2.111, 1.444]), np.array([-0.904, 1.171, 0.826]), rng.uniform(-2, 2, 3)):
        terms = model.terms(q, np.zeros(3))
        J, H = terms.J, terms.H
        V = null_space_basis(J)
        Lambda_H = extended_inertia(extended_jacobian(J, null_jacobian(V, H)), H)
        Lambda_I = extended_inertia(extended_jacobian(J, null_jacobian(V, np.eye(3))), H)
        assert np.abs(Lambda_H[:2, 2:]).max() <= 1e-12 * np.abs(Lambda_H).max()
        assert inertial_coupling(Lambda_H, 2) < 1e-12
        assert inertial_coupling(Lambda_I, 2) > 0.05
        # Eq. 25: the blocks are Lambda = (J H^-1 J^T)^-1 and Lambda_N = V^T H V.
        np.testing.assert_allclose(Lambda_H[:2, :2], task_inertia(J, H), rtol=1e-10)
        np.testing.assert_allclose(Lambda_H[2:, 2:], V.T @ H @ V, rtol=1e-10)


def test_planar_jacobian_derivatives_and_h(model):
    q, v = rng.uniform(-2, 2, 3), rng.normal(size=3)
    terms = model.terms(q, v)
    dJ, d2J = planar_jacobian_derivatives(terms.J)
    eps = 1e-6
    for k, e in enumerate(np.eye(3) * eps):
        J_plus, J_minus = model.terms(q + e, v).J, model.terms(q - e, v).J
        np.testing.assert_allclose((J_plus - J_minus) / (2 * eps), dJ[k], atol=1e-8)
        dJ_plus, _ = planar_jacobian_derivatives(J_plus)
        dJ_minus, _ = planar_jacobian_derivatives(J_minus)
        np.testing.assert_allclose((dJ_plus - dJ_minus) / (2 * eps), d2J[:, k], atol=1e-8)
    # Drake's bias acceleration h = J' q' is the identity's sum_k J_k q_k' q'.
    np.testing.assert_allclose(terms.h, np.tensordot(v, dJ, axes=1) @ v, atol=1e-12)


def test_mass_matrix_rate_is_the_derivative_along_q_dot(model):
    q, v = rng.uniform(-2, 2, 3), rng.normal(size=3)
    eps = 1e-6
    difference = (model.terms(q + eps * v, v).H - model.terms(q - eps * v, v).H) / (2 * eps)
    np.testing.assert_allclose(model.terms(q, v).H_dot, difference, atol=1e-8)


def test_manipulability_gradient_and_its_rate():
    """dm/dq_1 = 0 (turning the whole arm leaves m alone); the rest against differences of m
    computed from the tip formula alone."""
    q, v = np.array([0.3, 1.2, 0.9]), np.array([0.4, -0.7, 1.1])
    J = jacobian_from_lengths(q)
    dJ, d2J = planar_jacobian_derivatives(J)
    g = manipulability_gradient(J, dJ)
    assert g[0] == pytest.approx(0.0, abs=1e-14)
    eps = 1e-5
    m_of = lambda q: manipulability(jacobian_from_lengths(q))
    numeric = np.array([(m_of(q + e) - m_of(q - e)) / (2 * eps) for e in np.eye(3) * eps])
    np.testing.assert_allclose(g, numeric, atol=1e-6)

    def gradient_at(q):
        J = jacobian_from_lengths(q)
        return manipulability_gradient(J, planar_jacobian_derivatives(J)[0])

    h = 1e-5
    np.testing.assert_allclose(manipulability_gradient_rate(J, dJ, d2J, v), (gradient_at(q + h * v) - gradient_at(q - h * v)) / (2 * h), atol=1e-5)


def test_null_basis_and_null_jacobian_rates():
    q, v = np.array([0.3, 1.2, 0.9]), np.array([0.4, -0.7, 1.1])
    h = 1e-6
    J = lambda q: jacobian_from_lengths(q)
    J_dot = (J(q + h * v) - J(q - h * v)) / (2 * h)
    V_rate = null_space_basis_rate(J(q), J_dot)
    np.testing.assert_allclose(V_rate, (null_space_basis(J(q + h * v)) - null_space_basis(J(q - h * v))) / (2 * h), atol=1e-5)
    W_of = lambda q: H_TEST + 0.3 * np.diag(np.sin(q))
    W_dot = (W_of(q + h * v) - W_of(q - h * v)) / (2 * h)
    numeric = (null_jacobian(null_space_basis(J(q + h * v)), W_of(q + h * v)) - null_jacobian(null_space_basis(J(q - h * v)), W_of(q - h * v))) / (2 * h)
    np.testing.assert_allclose(null_jacobian_rate(null_space_basis(J(q)), V_rate, W_of(q), W_dot), numeric, atol=1e-5)


def test_desired_null_acceleration_is_the_exact_derivative(model):
    """x_Nd'' from the chain rule equals the central difference of x_Nd'(q) along q'."""
    q, v = np.array([-1.2, 1.6, 1.1]), np.array([0.3, -0.5, 0.8])

    def desired(q, v):
        terms = model.terms(q, v)
        dJ, d2J = planar_jacobian_derivatives(terms.J)
        V = null_space_basis(terms.J)
        V_dot = null_space_basis_rate(terms.J, np.tensordot(v, dJ, axes=1))
        g = manipulability_gradient(terms.J, dJ)
        g_dot = manipulability_gradient_rate(terms.J, dJ, d2J, v)
        return desired_null_velocity(V, terms.H, g, 100.0), desired_null_acceleration(V, V_dot, terms.H, terms.H_dot, g, g_dot, 100.0)

    h = 1e-6
    numeric = (desired(q + h * v, v)[0] - desired(q - h * v, v)[0]) / (2 * h)
    np.testing.assert_allclose(desired(q, v)[1], numeric, rtol=1e-6)


def test_null_flow_rate_of_the_heavy_arm(model):
    """sigma = d x_Nd' / d x_N at the manipulability ridge (kappa = 100): -5 to -23 1/s along the
    circle for the model file's masses (models/planar3/planar3_arm.sdf), so sigma T <= 0.1 at
    250 Hz."""
    sigmas = []
    for x in ([0.2, 0.0], [0.7, 0.0]):
        q, _ = null_space_climb([0.0, 2.0, 1.5], model.tip_and_jacobian, np.array(x))
        V = null_space_basis(model.terms(q, np.zeros(3)).J)[:, 0]
        terms = model.terms(q, V)
        dJ, d2J = planar_jacobian_derivatives(terms.J)
        V_dot = null_space_basis_rate(terms.J, np.tensordot(V, dJ, axes=1))
        g = manipulability_gradient(terms.J, dJ)
        # At the ridge V^T grad m = 0 and x_Nd' = 0; its rate along unit self-motion is sigma.
        assert abs(V @ g) < 1e-9
        sigmas.append(desired_null_acceleration(V[:, None], V_dot, terms.H, terms.H_dot, g, manipulability_gradient_rate(terms.J, dJ, d2J, V), 100.0)[0])
    assert -6.0 < sigmas[0] < -4.0 and -25.0 < sigmas[1] < -20.0


def test_null_space_climb_stops_on_the_ridge(model):
    q, steps = null_space_climb(np.radians([0.0, 120.0, 90.0]), model.tip_and_jacobian, np.array([0.2, 0.0]))
    tip, J = model.tip_and_jacobian(q)
    np.testing.assert_allclose(tip, [0.2, 0.0], atol=1e-12)
    g = manipulability_gradient(J, planar_jacobian_derivatives(J)[0])
    assert abs(null_space_basis(J)[:, 0] @ g) < 1e-9 and steps > 10
    # A maximum along the self-motion: moving either way along V lowers m.
    V = null_space_basis(J)[:, 0]
    for s in (-0.02, 0.02):
        q_moved = q + s * V
        for _ in range(5):  # back onto the tip's target (second order in s)
            tip_moved, J_moved = model.tip_and_jacobian(q_moved)
            q_moved = q_moved + np.linalg.pinv(J_moved) @ (np.array([0.2, 0.0]) - tip_moved)
        assert manipulability(model.tip_and_jacobian(q_moved)[1]) < manipulability(J)


def _law_inputs(model):
    """A sample's inputs to the laws at q = (-0.9, 1.2, 0.8) rad, q' = (0.2, -0.4, 0.6) rad/s:
    (the model's terms, q', V, V', the laws' keyword arguments: made-up errors and a 40 N push)."""
    q, v = np.array([-0.9, 1.2, 0.8]), np.array([0.2, -0.4, 0.6])
    terms = model.terms(q, v)
    V = null_space_basis(terms.J)
    dJ, _ = planar_jacobian_derivatives(terms.J)
    V_dot = null_space_basis_rate(terms.J, np.tensordot(v, dJ, axes=1))
    args = dict(xdd_d=np.array([0.3, -0.2]), e=np.array([1e-3, -2e-3]), e_dot=np.array([0.01, 0.02]), f=np.array([40.0, 1.0]),
                xdd_Nd=np.array([0.5]), eN_dot=np.array([0.1]), alpha=0.8, B_d=60 * np.eye(2), K_d=900 * np.eye(2), beta_N=20.0)
    return terms, v, V, V_dot, args


def test_general_law_equals_idic_for_w_equal_h_and_differs_for_identity(model):
    terms, v, V, V_dot, args = _law_inputs(model)
    J, H = terms.J, terms.H
    h_N_H = null_jacobian_rate(V, V_dot, H, terms.H_dot) @ v
    tau_idic = idic_torque(J, H, terms.n, terms.h, V, h_N_H, **args)[0]
    tau_general = extended_impedance_torque(J, null_jacobian(V, H), H, terms.n, terms.h, h_N_H, **args)
    np.testing.assert_allclose(tau_general, tau_idic, atol=1e-10)
    h_N_I = null_jacobian_rate(V, V_dot, np.eye(3), np.zeros((3, 3))) @ v
    tau_identity = extended_impedance_torque(J, null_jacobian(V, np.eye(3)), H, terms.n, terms.h, h_N_I, **args)
    assert np.abs(tau_identity - tau_idic).max() > 0.1
    # The closed loop of the general law (eq. 20 with M_Ed = Lambda_E): with the arm's
    # acceleration q'' = H^-1 (tau - n - J^T f), Lambda_E e_E'' + B_Ed e_E' + K_Ed e = alpha f_E.
    for W, h_N, tau in ((H, h_N_H, tau_general), (np.eye(3), h_N_I, tau_identity)):
        J_N = null_jacobian(V, W)
        q_ddot = np.linalg.solve(H, tau - terms.n - J.T @ args["f"])
        x_ddot = np.concatenate([J @ q_ddot + terms.h, J_N @ q_ddot + h_N])
        e_ddot = np.concatenate([args["xdd_d"], args["xdd_Nd"]]) - x_ddot
        Lambda_E = extended_inertia(extended_jacobian(J, J_N), H)
        B = np.block([[args["B_d"], np.zeros((2, 1))], [np.zeros((1, 2)), args["beta_N"] * Lambda_E[2:, 2:]]])
        lhs = Lambda_E @ e_ddot + B @ np.concatenate([args["e_dot"], args["eN_dot"]]) + np.concatenate([args["K_d"] @ args["e"], [0.0]])
        np.testing.assert_allclose(lhs, args["alpha"] * np.concatenate([args["f"], [0.0]]), atol=1e-9)


def test_a_chosen_tip_inertia_closes_the_loop_of_eq_22(model):
    """Eq. 22 with M_Ed = diag(m_d I_2, Lambda_N): with the arm's acceleration q'' = H^-1 (tau - n
    - J^T f), M_Ed e_E'' + B_Ed e_E' + K_Ed e = alpha f_E, for W = H and W = I (m_d = 2 kg); the
    torque is not eq. 23's, and the general law's `tip_mass_kg` gives the same."""
    from tactile_drake.control.extended_impedance_law import chosen_inertia_command

    terms, v, V, V_dot, args = _law_inputs(model)
    J, H = terms.J, terms.H
    for W, W_dot in ((H, terms.H_dot), (np.eye(3), np.zeros((3, 3)))):
        J_N, h_N = null_jacobian(V, W), null_jacobian_rate(V, V_dot, W, W_dot) @ v
        tau = chosen_inertia_command(J, J_N, H, terms.n, terms.h, h_N, **args, tip_mass_kg=2.0)
        np.testing.assert_allclose(extended_impedance_torque(J, J_N, H, terms.n, terms.h, h_N, **args, tip_mass_kg=2.0), tau, atol=1e-12)
        q_ddot = np.linalg.solve(H, tau - terms.n - J.T @ args["f"])
        e_ddot = np.concatenate([args["xdd_d"], args["xdd_Nd"]]) - np.concatenate([J @ q_ddot + terms.h, J_N @ q_ddot + h_N])
        Lambda_N = extended_inertia(extended_jacobian(J, J_N), H)[2:, 2:]
        M_Ed = np.block([[2.0 * np.eye(2), np.zeros((2, 1))], [np.zeros((1, 2)), Lambda_N]])
        B = np.block([[args["B_d"], np.zeros((2, 1))], [np.zeros((1, 2)), args["beta_N"] * Lambda_N]])
        lhs = M_Ed @ e_ddot + B @ np.concatenate([args["e_dot"], args["eN_dot"]]) + np.concatenate([args["K_d"] @ args["e"], [0.0]])
        np.testing.assert_allclose(lhs, args["alpha"] * np.concatenate([args["f"], [0.0]]), atol=1e-9)
        assert np.abs(tau - extended_impedance_torque(J, J_N, H, terms.n, terms.h, h_N, **args)).max() > 0.1


def test_static_force_formula():
    """K_d K_e (x_d - x_wall) / (K_d + alpha K_e) = 900 * 2e5 * 0.05 / (900 + 1.6e5) = 9e6 / 160900."""
    assert static_contact_force_n(900.0, 2.0e5, 0.8, 0.70, 0.65) == pytest.approx(9.0e6 / 160900.0, rel=1e-12)
    assert 9.0e6 / 160900.0 == pytest.approx(55.935, abs=5e-4)


def test_quintic_time_scaling():
    """u = 1/4: s = 10/64 - 15/256 + 6/1024 = 0.103515625, s' T = 30 u^2 (1 - u)^2 = 1.0546875,
    s'' T^2 = 60 u (1 - u)(1 - 2u) = 5.625; the peak rate 15 / (8 T) at u = 1/2."""
    s, s_dot, s_ddot = quintic_time_scaling(1.5, 6.0)
    assert s == pytest.approx(0.103515625, abs=1e-15)
    assert s_dot * 6.0 == pytest.approx(1.0546875, abs=1e-14)
    assert s_ddot * 36.0 == pytest.approx(5.625, abs=1e-13)
    assert quintic_time_scaling(3.0, 6.0)[:2] == pytest.approx((0.5, 15.0 / 48.0))
    assert quintic_time_scaling(-1.0, 6.0) == (0.0, 0.0, 0.0) and quintic_time_scaling(7.0, 6.0) == (1.0, 0.0, 0.0)


def test_the_seed_circle_crosses_the_wall_from_2_67_to_3_33_s():
    """x(t) = 0.45 + 0.25 cos(phi) > 0.65 where cos(phi) > 0.8: |s - 1/2| < 0.6435 / (2 pi)."""
    path = CircleThenDwell(np.array([0.45, 0.0]), 0.25, np.pi, 1.0, 6.0, 1.5, np.array([0.70, 0.0]))
    t = np.arange(0.0, 6.0, 1e-3)
    x = np.array([path.at(ti)[0][0] for ti in t])
    beyond = t[x > 0.65]
    assert beyond[0] == pytest.approx(2.67, abs=2e-3) and beyond[-1] == pytest.approx(3.33, abs=2e-3)
    assert path.at(3.0)[0] == pytest.approx([0.70, 0.0])
    assert path.at(1.5)[0][1] < 0  # counterclockwise from (0.2, 0): towards -y first
    # Velocity and acceleration are the derivatives of the position.
    for ti in (1.0, 2.9, 6.7):
        h = 1e-6
        np.testing.assert_allclose(path.at(ti)[1], (path.at(ti + h)[0] - path.at(ti - h)[0]) / (2 * h), atol=1e-6)
        np.testing.assert_allclose(path.at(ti)[2], (path.at(ti + h)[1] - path.at(ti - h)[1]) / (2 * h), atol=1e-5)
    assert path.at(9.0)[0] == pytest.approx([0.70, 0.0]) and np.all(path.at(9.0)[1] == 0)
