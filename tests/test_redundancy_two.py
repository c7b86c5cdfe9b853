"""Redundancy of degree two (tactile_drake/control/redundancy.py and extended_impedance_law.py on
the planar 4-link arm, r = n - m = 2): the n x 2 null basis and its rate against hand-worked
numbers and finite differences, eq. 25's block-diagonal Lambda_E, the laws' closed loop, and the
null flow's rate at 250 Hz, on the controller's model plant of the planar4 arm."""

import numpy as np
import pytest

from tactile_drake.arms.planar3 import planar3_tip_m, planar_jacobian_from_lengths
from tactile_drake.arms.planar4 import PLANAR4_LINK_LENGTHS_M
from tactile_drake.control.extended_impedance_law import (
    diagnostics_layout,
    extended_impedance_torque,
    idic_torque,
    impedance_command,
)
from tactile_drake.control.redundancy import (
    desired_null_acceleration,
    desired_null_velocity,
    extended_inertia,
    extended_jacobian,
    extended_jacobian_inverse,
    inertial_coupling,
    manipulability_gradient,
    manipulability_gradient_rate,
    null_jacobian,
    null_jacobian_rate,
    null_space_basis,
    null_space_basis_rate,
    null_space_climb,
    planar_jacobian_derivatives,
    task_inertia,
)
from tactile_drake.control.rigid_arm_model import PlanarArmModel

rng = np.random.default_rng(11)
# The hand-worked pose q = (0, 90, 0, 0) degrees: the joints at (0, 0), (0.3, 0), (0.3, 0.3),
# (0.3, 0.55) and the tip at (0.3, 0.70); column i of J is the 90-degree turn of (tip - joint i):
# (-0.70, 0.30), (-0.70, 0), (-0.40, 0), (-0.15, 0).
Q_HAND = np.radians([0.0, 90.0, 0.0, 0.0])
J_HAND = np.array([[-0.70, -0.70, -0.40, -0.15], [0.30, 0.0, 0.0, 0.0]])


@pytest.fixture(scope="module")
def model():
    return PlanarArmModel("planar4")


def tip_from_lengths(q):
    return planar3_tip_m(q, PLANAR4_LINK_LENGTHS_M)


def jacobian_from_lengths(q):
    return planar_jacobian_from_lengths(q, PLANAR4_LINK_LENGTHS_M)


def test_the_plant_is_the_planar_arm_of_the_stated_lengths(model):
    terms = model.terms(Q_HAND, np.zeros(4))
    np.testing.assert_allclose(terms.tip_m, [0.3, 0.7], atol=1e-12)
    np.testing.assert_allclose(terms.J, J_HAND, atol=1e-12)
    q = rng.uniform(-2, 2, 4)
    np.testing.assert_allclose(model.terms(q, np.zeros(4)).tip_m, tip_from_lengths(q), atol=1e-12)
    np.testing.assert_allclose(model.terms(q, np.zeros(4)).J, jacobian_from_lengths(q), atol=1e-12)
    assert PLANAR4_LINK_LENGTHS_M.sum() == pytest.approx(1.0)


def test_hand_worked_null_basis():
    """At Q_HAND, J_a = [[-0.7, -0.7], [0.3, 0]] and J_b = [[-0.4, -0.15], [0, 0]]: J_a X = -J_b
    gives X = [[0, 0], [-4/7, -3/14]], so the columns are (0, -4/7, 1, 0) and (0, -3/14, 0, 1),
    of lengths sqrt(65)/7 and sqrt(205)/14: V = [(0, -4, 7, 0) / sqrt(65), (0, -3, 0, 14) / sqrt(205)].
    Joint 1 takes no part in either: at this pose it alone moves the tip along y."""
    V = null_space_basis(J_HAND)
    expected = np.array([[0.0, -4.0, 7.0, 0.0], [0.0, -3.0, 0.0, 14.0]]).T / np.sqrt([65.0, 205.0])
    np.testing.assert_allclose(V, expected, atol=1e-15)
    np.testing.assert_allclose(J_HAND @ V, 0.0, atol=1e-15)


def test_null_basis_spans_the_null_space_with_unit_columns_and_its_rate_is_the_derivative():
    h = 1e-6
    for _ in range(5):
        q, v = rng.uniform(-2, 2, 4), rng.normal(size=4)
        J = jacobian_from_lengths(q)
        V = null_space_basis(J)
        assert V.shape == (4, 2)
        np.testing.assert_allclose(J @ V, 0.0, atol=1e-13)
        np.testing.assert_allclose(np.linalg.norm(V, axis=0), 1.0, atol=1e-14)
        assert np.linalg.matrix_rank(V) == 2
        J_dot = (jacobian_from_lengths(q + h * v) - jacobian_from_lengths(q - h * v)) / (2 * h)
        numeric = (null_space_basis(jacobian_from_lengths(q + h * v)) - null_space_basis(jacobian_from_lengths(q - h * v))) / (2 * h)
        np.testing.assert_allclose(null_space_basis_rate(J, J_dot), numeric, atol=1e-6)


def test_the_general_basis_is_the_cross_product_for_one_degree():
    """The split basis [-J_a^-1 J_b; 1] / |.| of a 2 x 3 J is the cross product's unit vector
    times the sign of det J_a; `null_space_basis` keeps the cross product there (smooth through
    det J_a = 0)."""
    for _ in range(5):
        J = rng.normal(size=(2, 3))
        column = np.append(-np.linalg.solve(J[:, :2], J[:, 2:]), 1.0)
        np.testing.assert_allclose(column / np.linalg.norm(column) * np.sign(np.linalg.det(J[:, :2])), null_space_basis(J)[:, 0], atol=1e-12)


def test_lambda_e_is_block_diagonal_for_w_equal_h_only(model):
    """Eq. 25 with r = 2: the 2 x 2 coupling block J_W^+T H V is zero for W = H and not for W = I;
    the blocks are Lambda = (J H^-1 J^T)^-1 and Lambda_N = V^T H V (2 x 2)."""
    for _ in range(4):
        q = rng.uniform(-2, 2, 4)
        terms = model.terms(q, np.zeros(4))
        J, H = terms.J, terms.H
        V = null_space_basis(J)
        J_E = extended_jacobian(J, null_jacobian(V, H))
        np.testing.assert_allclose(np.linalg.inv(J_E), extended_jacobian_inverse(J, V, H), atol=1e-9)
        Lambda_H = extended_inertia(J_E, H)
        Lambda_I = extended_inertia(extended_jacobian(J, null_jacobian(V, np.eye(4))), H)
        assert inertial_coupling(Lambda_H, 2) < 1e-12
        assert inertial_coupling(Lambda_I, 2) > 0.05
        np.testing.assert_allclose(Lambda_H[:2, :2], task_inertia(J, H), rtol=1e-10)
        np.testing.assert_allclose(Lambda_H[2:, 2:], V.T @ H @ V, rtol=1e-10)


def _law_inputs(model):
    q, v = np.array([-0.9, 1.0, 0.7, 0.5]), np.array([0.2, -0.4, 0.6, -0.3])
    terms = model.terms(q, v)
    V = null_space_basis(terms.J)
    dJ, _ = planar_jacobian_derivatives(terms.J)
    V_dot = null_space_basis_rate(terms.J, np.tensordot(v, dJ, axes=1))
    args = dict(xdd_d=np.array([0.3, -0.2]), e=np.array([1e-3, -2e-3]), e_dot=np.array([0.01, 0.02]), f=np.array([40.0, 1.0]),
                xdd_Nd=np.array([0.5, -0.3]), eN_dot=np.array([0.1, 0.05]), alpha=0.8, B_d=60 * np.eye(2), K_d=900 * np.eye(2), beta_N=20.0)
    return terms, v, V, V_dot, args


def test_the_laws_close_the_loop_of_eq_20_with_two_null_rows(model):
    """With the arm's acceleration q'' = H^-1 (tau - n - J^T f): the general law gives
    Lambda_E e_E'' + B_Ed e_E' + K_Ed e = alpha f_E (4 rows) for W = H and W = I, the IDIC equals it
    for W = H, and its null rows read e_N'' + beta_N e_N' = 0 whatever f."""
    terms, v, V, V_dot, args = _law_inputs(model)
    J, H = terms.J, terms.H
    h_N_H = null_jacobian_rate(V, V_dot, H, terms.H_dot) @ v
    tau_idic = idic_torque(J, H, terms.n, terms.h, V, h_N_H, **args)[0]
    tau_general = extended_impedance_torque(J, null_jacobian(V, H), H, terms.n, terms.h, h_N_H, **args)
    np.testing.assert_allclose(tau_general, tau_idic, atol=1e-10)
    h_N_I = null_jacobian_rate(V, V_dot, np.eye(4), np.zeros((4, 4))) @ v
    tau_identity = extended_impedance_torque(J, null_jacobian(V, np.eye(4)), H, terms.n, terms.h, h_N_I, **args)
    assert np.abs(tau_identity - tau_idic).max() > 0.1
    for W, h_N, tau in ((H, h_N_H, tau_general), (np.eye(4), h_N_I, tau_identity)):
        J_N = null_jacobian(V, W)
        q_ddot = np.linalg.solve(H, tau - terms.n - J.T @ args["f"])
        e_ddot = np.concatenate([args["xdd_d"], args["xdd_Nd"]]) - np.concatenate([J @ q_ddot + terms.h, J_N @ q_ddot + h_N])
        Lambda_E = extended_inertia(extended_jacobian(J, J_N), H)
        B = np.block([[args["B_d"], np.zeros((2, 2))], [np.zeros((2, 2)), args["beta_N"] * Lambda_E[2:, 2:]]])
        lhs = Lambda_E @ e_ddot + B @ np.concatenate([args["e_dot"], args["eN_dot"]]) + np.concatenate([args["K_d"] @ args["e"], [0.0, 0.0]])
        np.testing.assert_allclose(lhs, args["alpha"] * np.concatenate([args["f"], [0.0, 0.0]]), atol=1e-9)
        if W is H:
            np.testing.assert_allclose(e_ddot[2:] + args["beta_N"] * args["eN_dot"], 0.0, atol=1e-9)


def test_the_asked_self_motion_does_not_depend_on_the_basis(model):
    """V x_Nd' = kappa V (V^T H V)^-1 V^T grad m is the same for any basis V T of the null space
    (T invertible): the law asks the same joint motion whichever basis names it."""
    q = np.array([-0.9, 1.0, 0.7, 0.5])
    terms = model.terms(q, np.zeros(4))
    V = null_space_basis(terms.J)
    g = manipulability_gradient(terms.J, planar_jacobian_derivatives(terms.J)[0])
    T = np.array([[2.0, 0.5], [-0.3, 1.5]])
    np.testing.assert_allclose(V @ desired_null_velocity(V, terms.H, g, 100.0), (V @ T) @ desired_null_velocity(V @ T, terms.H, g, 100.0), atol=1e-12)


def test_the_null_flow_is_slow_enough_for_250_hz(model):
    """sigma, the eigenvalues of d x_Nd' / d x_N on the manipulability's ridge (kappa = 100), along
    the seed's circle for the model file's masses (models/planar4/planar4_arm.sdf): both real and
    negative, |sigma| T <= 0.12 at the 4 ms sample (the 3-link arm's 0.09), where the links' own
    inertias would give 0.34."""
    rates = []
    for x in ([0.2, 0.0], [0.45, -0.25], [0.7, 0.0]):
        q, _ = null_space_climb(np.radians([0.0, 100.0, 60.0, 60.0]), model.tip_and_jacobian, np.array(x))
        V = null_space_basis(model.terms(q, np.zeros(4)).J)
        columns = []
        for k in range(2):
            terms = model.terms(q, V[:, k])
            dJ, d2J = planar_jacobian_derivatives(terms.J)
            g = manipulability_gradient(terms.J, dJ)
            assert np.abs(V.T @ g).max() < 1e-9  # on the ridge: x_Nd' = 0
            V_dot = null_space_basis_rate(terms.J, np.tensordot(V[:, k], dJ, axes=1))
            columns.append(desired_null_acceleration(V, V_dot, terms.H, terms.H_dot, g, manipulability_gradient_rate(terms.J, dJ, d2J, V[:, k]), 100.0))
        sigma = np.linalg.eigvals(np.array(columns).T)
        assert np.all(np.abs(sigma.imag) < 1e-9) and np.all(sigma.real < 0)
        rates.extend(sigma.real)
    assert max(abs(s) for s in rates) * 0.004 <= 0.12


def test_one_sample_of_the_controller_fills_two_null_coordinates(model):
    """`impedance_command` on the 4-link arm: the diagnostics' null fields are blocks of two (the
    layout of r = 2), the measured null velocity under W = H is J_N q', and the error is the
    desired less it."""
    q, v = np.array([-0.9, 1.0, 0.7, 0.5]), np.array([0.2, -0.4, 0.6, -0.3])
    terms = model.terms(q, v)
    tau, diagnostics = impedance_command(terms, v, terms.tip_m, np.zeros(2), np.zeros(2), np.zeros(2), "idic", "inertia", 0.8, 60 * np.eye(2), 900 * np.eye(2), 100.0, 20.0)
    layout = diagnostics_layout(2)
    assert tau.shape == (4,) and diagnostics.shape == (layout.size,)
    V = null_space_basis(terms.J)
    measured = diagnostics[layout["null_velocity_inertia_rad_per_s"]]
    np.testing.assert_allclose(measured, null_jacobian(V, terms.H) @ v, atol=1e-12)
    np.testing.assert_allclose(diagnostics[layout["null_velocity_error_rad_per_s"]], diagnostics[layout["null_velocity_desired_rad_per_s"]] - measured, atol=1e-12)
    np.testing.assert_allclose(diagnostics[layout["null_inertia_kg_m2"]], np.diag(V.T @ terms.H @ V), atol=1e-12)
    assert diagnostics[layout["inertial_coupling"]] < 1e-12
