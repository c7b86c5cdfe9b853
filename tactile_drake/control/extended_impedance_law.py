"""Seed 002's control laws (Oh, Chung and Youm, section 4), as plain functions: the inertially
decoupled impedance controller (eqs. 24, 28, 29), the general extended impedance law for any
metric W (eq. 23), eq. 22 with a chosen desired inertia, a plain operational-space controller,
the static contact force, and one control sample (`impedance_command`) from the controller
model's terms and the readings to the torque. The kinematic and dynamic decomposition they use
(J_E, Lambda_E, the null space, the manipulability) is `tactile_drake.control.redundancy`'s."""

import numpy as np

from tactile_drake.base.signal_layout import SignalLayout
from tactile_drake.control.redundancy import (
    desired_null_acceleration,
    desired_null_velocity,
    extended_inertia,
    extended_jacobian,
    inertial_coupling,
    manipulability,
    manipulability_gradient,
    manipulability_gradient_rate,
    null_jacobian,
    null_jacobian_rate,
    null_space_basis,
    null_space_basis_rate,
    planar_jacobian_derivatives,
    task_inertia,
)


# --- The control laws (section 4) --------------------------------------------------------------


def idic_torque(J, H, n, h, V, h_N, xdd_d, e, e_dot, f, xdd_Nd, eN_dot, alpha, B_d, K_d, beta_N):
    """The inertially decoupled impedance controller, W = H (eqs. 24, 28, 29):

        tau   = tau_P + tau_N + n
        tau_P = J^T [Lambda (x_d'' - h) + B_d e' + K_d e] + (1 - alpha) J^T f
        tau_N = H V [x_Nd'' + beta_N e_N' - h_N]

    with B_N = beta_N Lambda_N. f is the force the tip exerts on the environment (N), e = x_d - x
    (m), e_N' = x_Nd' - x_N' (rad/s), h = J' q', h_N = J_N' q' for W = H. Returns
    (tau, tau_P, tau_N), N m.
    """
    J = np.asarray(J, dtype=float)
    Lambda = task_inertia(J, H)
    tau_P = J.T @ (Lambda @ (xdd_d - h) + B_d @ e_dot + K_d @ e) + (1.0 - alpha) * J.T @ f
    tau_N = H @ V @ (xdd_Nd + beta_N * eN_dot - h_N)
    return tau_P + tau_N + n, tau_P, tau_N


def extended_impedance_torque(J, J_N, H, n, h, h_N, xdd_d, e, e_dot, f, xdd_Nd, eN_dot, alpha, B_d, K_d, beta_N, tip_mass_kg=None):
    """The general extended impedance law (eqs. 23 and 14) for any metric W (in J_N, h_N):

        f_Ec = Lambda_E (x_Ed'' - h_E) + B_Ed e_E' + K_Ed e + (1 - alpha) f_E + J_E^-T n
        tau  = J_E^T f_Ec

    with the full Lambda_E (eq. 17), B_Ed = diag(B_d, beta_N Lambda_N), Lambda_N = V^T H V the
    null block of Lambda_E, K_Ed = [K_d; 0] and f_E = [f; 0] (eqs. 19, 21). For W = H it equals
    `idic_torque`.

    With `tip_mass_kg` given, eq. 22 instead, the desired inertia M_Ed chosen
    (`chosen_inertia_command`): M_Ed = diag(m_d I_m, Lambda_N), the tip's a mass m_d and the
    null block the arm's own. Returns tau, N m.
    """
    if tip_mass_kg is not None:
        return chosen_inertia_command(J, J_N, H, n, h, h_N, xdd_d, e, e_dot, f, xdd_Nd, eN_dot, alpha, B_d, K_d, beta_N, tip_mass_kg)
    J_E, Lambda_E, xdd_Ed, h_E, damping, stiffness, f_E = _extended_terms(J, J_N, H, h, h_N, xdd_d, e, e_dot, f, xdd_Nd, eN_dot, B_d, K_d, beta_N)
    f_Ec = Lambda_E @ (xdd_Ed - h_E) + damping + stiffness + (1.0 - alpha) * f_E + np.linalg.solve(J_E.T, n)
    return J_E.T @ f_Ec


def _extended_terms(J, J_N, H, h, h_N, xdd_d, e, e_dot, f, xdd_Nd, eN_dot, B_d, K_d, beta_N):
    """What eqs. 22 and 23 share, in extended coordinates: (J_E, Lambda_E, x_Ed'', h_E,
    B_Ed e_E' with B_N = beta_N Lambda_N, K_Ed e, f_E = [f; 0])."""
    J = np.asarray(J, dtype=float)
    m = J.shape[0]
    J_E = extended_jacobian(J, J_N)
    Lambda_E = extended_inertia(J_E, H)
    Lambda_N = Lambda_E[m:, m:]
    r = len(Lambda_N)
    xdd_Ed = np.concatenate([xdd_d, np.atleast_1d(xdd_Nd)])
    h_E = np.concatenate([h, np.atleast_1d(h_N)])
    damping = np.concatenate([B_d @ e_dot, beta_N * Lambda_N @ np.atleast_1d(eN_dot)])
    stiffness = np.concatenate([K_d @ e, np.zeros(r)])
    f_E = np.concatenate([np.asarray(f, dtype=float), np.zeros(r)])
    return J_E, Lambda_E, xdd_Ed, h_E, damping, stiffness, f_E


def chosen_inertia_command(J, J_N, H, n, h, h_N, xdd_d, e, e_dot, f, xdd_Nd, eN_dot, alpha, B_d, K_d, beta_N, tip_mass_kg: float):
    """Eq. 22, the extended impedance with a chosen desired inertia M_Ed:

        f_Ec = Lambda_E {x_Ed'' - h_E + M_Ed^-1 [B_Ed e_E' + K_Ed e - alpha f_E]} + J_E^-T n + f_E
        tau  = J_E^T f_Ec

    with M_Ed = diag(m_d I_m, Lambda_N) (the null block the arm's own: its row then reads
    e_N'' + beta_N e_N' = 0 as under eq. 23), B_Ed, K_Ed and f_E as in
    `extended_impedance_torque`. Re-derived: the arm in extended coordinates is
    Lambda_E (x_E'' - h_E) + J_E^-T n + f_E = f_Ec (tau = J_E^T f_Ec into H q'' + n + J^T f = tau,
    q'' = J_E^-1 (x_E'' - h_E), J_E^-T J^T f = f_E), and the target (eq. 20) asks
    x_E'' = x_Ed'' + M_Ed^-1 [B_Ed e_E' + K_Ed e - alpha f_E]. The print's eta_E(q, q') stands for
    J_E^-T n - Lambda_E h_E. With M_Ed = Lambda_E it is eq. 23; with another M_Ed the force f is
    fed back (the wrist sensor's), which eq. 23 avoids: the seed's reason for choosing Lambda_E
    (Newman's passivity condition). Returns tau, N m."""
    J_E, Lambda_E, xdd_Ed, h_E, damping, stiffness, f_E = _extended_terms(J, J_N, H, h, h_N, xdd_d, e, e_dot, f, xdd_Nd, eN_dot, B_d, K_d, beta_N)
    m = len(xdd_d)
    Lambda_N = Lambda_E[m:, m:]
    r = len(Lambda_N)
    M_Ed = np.block([[tip_mass_kg * np.eye(m), np.zeros((m, r))], [np.zeros((r, m)), Lambda_N]])
    f_Ec = Lambda_E @ (xdd_Ed - h_E + np.linalg.solve(M_Ed, damping + stiffness - alpha * f_E)) + np.linalg.solve(J_E.T, n) + f_E
    return J_E.T @ f_Ec


def operational_space_torque(J, H, n, h, xdd_d, e, e_dot, f, alpha, B_d, K_d):
    """A plain operational-space impedance controller (Khatib's task-space dynamics, eq. 26,
    with the same impedance and force scaling) and no null-space control:
    tau = J^T [Lambda (x_d'' - h) + B_d e' + K_d e + (1 - alpha) f] + n. The self-motion is
    left to itself."""
    J = np.asarray(J, dtype=float)
    Lambda = task_inertia(J, H)
    return J.T @ (Lambda @ (xdd_d - h) + B_d @ e_dot + K_d @ e + (1.0 - alpha) * np.asarray(f)) + n


def static_contact_force_n(K_d: float, K_e: float, alpha: float, x_d_m: float, x_wall_m: float) -> float:
    """The steady force against a linear wall of stiffness K_e at x_wall under the impedance
    (K_d, alpha) held at x_d: at rest alpha f = K_d (x_d - x) and f = K_e (x - x_wall), so
    f = K_d K_e (x_d - x_wall) / (K_d + alpha K_e)."""
    return K_d * K_e * (x_d_m - x_wall_m) / (K_d + alpha * K_e)


# --- One control sample: the model's terms and the readings in, the torque out ----------------

# The laws a controller can run.
IDIC = "idic"  # eqs. 28-29, W = H
GENERAL = "general"  # eq. 23 with the full Lambda_E, any W
OPERATIONAL_SPACE = "operational_space"  # no null-space control
LAWS = (IDIC, GENERAL, OPERATIONAL_SPACE)
# The metrics W.
INERTIA = "inertia"  # W = H(q)
IDENTITY = "identity"  # W = I
WEIGHTINGS = (INERTIA, IDENTITY)

# The entries of `impedance_command`'s diagnostics, by name, for r degrees of redundancy. The null
# velocities are in unit-V coordinates (rad/s, one per column of V): x_N' = J_N q' with J_N of
# W = H and of W = I; `null_velocity_error` is x_Nd' - x_N' with the controller's own W (W = H for
# the operational-space law, which has none); `null_inertia_kg_m2` the diagonal of Lambda_N.
def diagnostics_layout(r: int = 1) -> SignalLayout:
    """The diagnostics' layout of a controller with r degrees of redundancy (r = 1: one element a
    null field, as `DIAGNOSTICS`; r > 1: a block of r)."""
    null = lambda name: name if r == 1 else (name, r)
    return SignalLayout(
        ("tip_m", 2),
        ("tip_velocity_m_per_s", 2),
        null("null_velocity_inertia_rad_per_s"),
        null("null_velocity_identity_rad_per_s"),
        null("null_velocity_desired_rad_per_s"),
        null("null_velocity_error_rad_per_s"),
        "manipulability_m2",
        "inertial_coupling",
        ("force_W_n", 2),
        null("null_inertia_kg_m2"),
    )


# The 3-link arm's (r = 1).
DIAGNOSTICS = diagnostics_layout(1)


def impedance_command(terms, q_dot, x_d, xd_d, xdd_d, f_W, law: str, weighting: str, alpha, B_d, K_d, kappa, beta_N, tip_mass_kg=None):
    """One sample of an extended impedance controller.

    Args:
        terms: the controller model's `PlanarArmTerms` at the encoders' (q, q').
        q_dot: the encoders' joint rates, rad/s.
        x_d, xd_d, xdd_d: the desired tip point, m, m/s, m/s^2.
        f_W: the force the tip exerts on the environment, in the plane (the wrist sensor's), N.
        law: IDIC, GENERAL or OPERATIONAL_SPACE; weighting: INERTIA or IDENTITY (IDIC needs
            INERTIA).
        alpha, B_d, K_d, kappa, beta_N: the seed's impedance (eq. 30) and null-motion gains.
        tip_mass_kg: the general law's desired tip inertia (eq. 22, `chosen_inertia_command`);
            None: the arm's own (eq. 23).
    Returns:
        (tau (n,), N m; diagnostics, laid out by `diagnostics_layout(n - 2)`).
    """
    J, H, H_dot, n = terms.J, terms.H, terms.H_dot, terms.n
    dJ, d2J = planar_jacobian_derivatives(J)
    J_dot = np.tensordot(q_dot, dJ, axes=1)
    V = null_space_basis(J)
    V_dot = null_space_basis_rate(J, J_dot)
    eye, zero = np.eye(len(q_dot)), np.zeros((len(q_dot), len(q_dot)))
    W, W_dot = (H, H_dot) if weighting == INERTIA else (eye, zero)
    J_N = null_jacobian(V, W)
    h_N = null_jacobian_rate(V, V_dot, W, W_dot) @ q_dot
    grad_m = manipulability_gradient(J, dJ)
    xd_Nd = desired_null_velocity(V, H, grad_m, kappa)
    xdd_Nd = desired_null_acceleration(V, V_dot, H, H_dot, grad_m, manipulability_gradient_rate(J, dJ, d2J, q_dot), kappa)
    eN_dot = xd_Nd - J_N @ q_dot
    e, e_dot = x_d - terms.tip_m, xd_d - terms.tip_velocity_m_per_s
    if law == IDIC:
        if weighting != INERTIA:
            raise ValueError("the IDIC (eqs. 28-29) holds for W = H only: use the general law for another W")
        tau = idic_torque(J, H, n, terms.h, V, h_N, xdd_d, e, e_dot, f_W, xdd_Nd, eN_dot, alpha, B_d, K_d, beta_N)[0]
    elif law == GENERAL:
        tau = extended_impedance_torque(J, J_N, H, n, terms.h, h_N, xdd_d, e, e_dot, f_W, xdd_Nd, eN_dot, alpha, B_d, K_d, beta_N, tip_mass_kg)
    elif law == OPERATIONAL_SPACE:
        tau = operational_space_torque(J, H, n, terms.h, xdd_d, e, e_dot, f_W, alpha, B_d, K_d)
    else:
        raise ValueError(f"unknown law {law!r}; expected one of {', '.join(LAWS)}")
    J_N_inertia = J_N if weighting == INERTIA else null_jacobian(V, H)
    layout = diagnostics_layout(V.shape[1])
    null = lambda value: value if V.shape[1] > 1 else value[0]
    diagnostics = np.zeros(layout.size)
    diagnostics[layout["tip_m"]] = terms.tip_m
    diagnostics[layout["tip_velocity_m_per_s"]] = terms.tip_velocity_m_per_s
    diagnostics[layout["null_velocity_inertia_rad_per_s"]] = null(J_N_inertia @ q_dot)
    diagnostics[layout["null_velocity_identity_rad_per_s"]] = null(null_jacobian(V, eye) @ q_dot)
    diagnostics[layout["null_velocity_desired_rad_per_s"]] = null(xd_Nd)
    diagnostics[layout["null_velocity_error_rad_per_s"]] = null(eN_dot)
    diagnostics[layout["manipulability_m2"]] = manipulability(J)
    diagnostics[layout["inertial_coupling"]] = inertial_coupling(extended_inertia(extended_jacobian(J, J_N), H), len(x_d))
    diagnostics[layout["force_W_n"]] = f_W
    diagnostics[layout["null_inertia_kg_m2"]] = null(np.diag(V.T @ H @ V))
    return tau, diagnostics
