"""Redundancy resolution and the extended task space of seed 002 (Oh, Chung and Youm, "Extended
impedance control of redundant manipulators"), as plain functions of the arm's J, h = J'q',
H and n at one configuration.

Notation (the seed's): n joints, an m-dimensional task, r = n - m; J (m x n) the tip Jacobian,
H (n x n) the joint-space inertia, n(q, q') the Coriolis (and gravity) torque, W a symmetric
positive definite metric on joint velocities, V (n x r) a basis of the null space of J.

Every formula was re-derived from the physics; where the OCR'd text lost or garbled a symbol
the function's docstring says so. The re-derivations:

- J_E = [J; J_N] with J_N = (V^T W V)^-1 V^T W has the inverse [J_W^+ V] for every W: J J_W^+ =
  I, J V = 0, J_N J_W^+ = (V^T W V)^-1 V^T J^T (J W^-1 J^T)^-1 = 0 and J_N V = I.
- Lambda_E = J_E^-T H J_E^-1 has the off-diagonal block J_W^+T H V, zero for W = H (then
  J_H^+T H V = Lambda J V = 0) and not in general (eq. 25 holds for W = H only).
- The control law (eq. 23) makes the closed loop Lambda_E e_E'' + B_Ed e_E' + K_Ed e = alpha f_E
  (eq. 20 with M_Ed = Lambda_E): substitute tau = J_E^T f_Ec into H q'' + n + J^T f = tau and
  q'' = J_E^-1 (x_E'' - h_E). For W = H the null row reads e_N'' + beta_N e_N' = 0, untouched
  by f; for W = I it carries -Lambda_N^-1 Lambda_Nx e'', which an impact makes large.

The null-space basis (`null_space_basis`) has unit columns, so that x_N' is the joint-space speed
of the self-motion along each, rad/s. For one degree of redundancy (r = 1, the seed's planar
3-link arm) V is the unit vector along the generalised cross product of J's rows; for r > 1 (the
planar 4-link arm) its columns are those of [-J_a^-1 J_b; I_r], J = [J_a J_b] split after the
first m joints, each scaled to unit length. Every formula above holds for any full-rank V (n x r):
J_N, Lambda_E and the laws take V as it is, and the self-motion they ask, V x_Nd', does not depend
on the basis chosen.
"""

import numpy as np

from tactile_drake.base.vector3 import cross

# --- Kinematic decomposition (seed 002, section 3.1) -------------------------------------------


def weighted_pseudo_inverse(J, W):
    """J_W^+ = W^-1 J^T (J W^-1 J^T)^-1 (eq. 7): the right inverse of J that minimises the
    W-norm q'^T W q' of the joint velocity for a given tip velocity."""
    J, W = np.asarray(J, dtype=float), np.asarray(W, dtype=float)
    W_inv_Jt = np.linalg.solve(W, J.T)
    return W_inv_Jt @ np.linalg.inv(J @ W_inv_Jt)


def null_space_basis(J):
    """V (n x r) with J V = 0 for an m x n Jacobian of full rank m (r = n - m >= 1), each column of
    unit Euclidean length, smooth in q.

    r = 1 with m = 2 (the 3-link arm): V is the cross product of J's two rows (the generalised
    cross product, c_i = (-1)^i times the minor of J without column i), divided by its length. By
    the Cauchy-Binet formula that length is sqrt(det(J J^T)), the manipulability m: V is smooth
    and keeps its sign wherever the arm is not singular, so x_N' = J_N q' is a continuous signal.

    Otherwise (r = 2 on the 4-link arm): J = [J_a J_b] split after the first m joints; the columns
    of V0 = [-J_a^-1 J_b; I_r] span the null space (J V0 = J_b - J_b = 0) and are independent
    (their last r rows are I_r); each is scaled to unit length. Column k is the self-motion that
    turns joint m + k alone of the last r, the first m joints keeping the tip still. It is smooth
    wherever J_a is regular: for a planar arm, wherever the tip does not lie on the line of link 1
    (joints 1 and 2 and the tip collinear). For r = 1 it is the cross product's unit vector times
    the sign of det J_a. Unit columns make each x_N an angle (rad) of joint-space self-motion,
    whatever the metric W.
    """
    J = np.asarray(J, dtype=float)
    m, n = J.shape
    if n <= m:
        raise ValueError(f"null_space_basis: a {m} x {n} Jacobian leaves no redundancy (n must exceed m)")
    if (m, n) == (2, 3):
        c = cross(J[0], J[1])
        return (c / np.linalg.norm(c))[:, None]
    V0 = np.vstack([-np.linalg.solve(J[:, :m], J[:, m:]), np.eye(n - m)])
    return V0 / np.linalg.norm(V0, axis=0)


def null_space_basis_rate(J, J_dot):
    """V' along the motion, for V of `null_space_basis`.

    r = 1, m = 2: with c = J_1 x J_2, c' = J_1' x J_2 + J_1 x J_2' and V' = (I - V V^T) c' / |c|.
    Otherwise: X = -J_a^-1 J_b solves J_a X + J_b = 0, so J_a' X + J_a X' + J_b' = 0 and
    X' = -J_a^-1 (J_b' + J_a' X); V0' = [X'; 0], and each unit column v = v0 / |v0| has
    v' = (I - v v^T) v0' / |v0|.
    """
    J, J_dot = np.asarray(J, dtype=float), np.asarray(J_dot, dtype=float)
    m, n = J.shape
    if (m, n) == (2, 3):
        c = cross(J[0], J[1])
        c_dot = cross(J_dot[0], J[1]) + cross(J[0], J_dot[1])
        norm = np.linalg.norm(c)
        v = c / norm
        return ((c_dot - v * (v @ c_dot)) / norm)[:, None]
    J_a, J_b = J[:, :m], J[:, m:]
    X = -np.linalg.solve(J_a, J_b)
    V0 = np.vstack([X, np.eye(n - m)])
    V0_dot = np.vstack([-np.linalg.solve(J_a, J_dot[:, m:] + J_dot[:, :m] @ X), np.zeros((n - m, n - m))])
    norms = np.linalg.norm(V0, axis=0)
    V = V0 / norms
    return (V0_dot - V * np.sum(V * V0_dot, axis=0)) / norms


def null_jacobian(V, W):
    """J_N = (V^T W V)^-1 V^T W (eq. 10): the null velocity x_N' of a joint velocity q', the
    coefficients of its homogeneous part on V in the W-orthogonal split q' = J_W^+ x' + V x_N'."""
    V, W = np.asarray(V, dtype=float), np.asarray(W, dtype=float)
    return np.linalg.solve(V.T @ W @ V, V.T @ W)


def null_jacobian_rate(V, V_dot, W, W_dot):
    """J_N' (for h_N = J_N' q', eq. 27): with M = V^T W V,
    J_N' = -M^-1 M' M^-1 V^T W + M^-1 (V'^T W + V^T W'), M' = V'^T W V + V^T W' V + V^T W V'."""
    V, V_dot, W, W_dot = (np.asarray(a, dtype=float) for a in (V, V_dot, W, W_dot))
    M = V.T @ W @ V
    M_dot = V_dot.T @ W @ V + V.T @ W_dot @ V + V.T @ W @ V_dot
    M_inv = np.linalg.inv(M)
    return -M_inv @ M_dot @ M_inv @ V.T @ W + M_inv @ (V_dot.T @ W + V.T @ W_dot)


def extended_jacobian(J, J_N):
    """J_E = [J; J_N] (eq. 12), square (n x n) and invertible away from singularities."""
    return np.vstack([np.asarray(J, dtype=float), np.asarray(J_N, dtype=float)])


def extended_jacobian_inverse(J, V, W):
    """J_E^-1 = [J_W^+ V] (derived in the module docstring), for every W."""
    return np.hstack([weighted_pseudo_inverse(J, W), np.asarray(V, dtype=float)])


# --- Dynamic decomposition (section 3.2) ----------------------------------------------------


def task_inertia(J, H):
    """Lambda = (J H^-1 J^T)^-1, the operational-space (pseudo-)inertia of the tip (eq. 25), kg."""
    J = np.asarray(J, dtype=float)
    return np.linalg.inv(J @ np.linalg.solve(H, J.T))


def extended_inertia(J_E, H):
    """Lambda_E = J_E^-T H J_E^-1 (eq. 17): the blocks J_W^+T H J_W^+ (tip, kg), J_W^+T H V
    (coupling) and V^T H V (null inertia Lambda_N, kg m^2 per rad^2 for unit V)."""
    J_E_inv = np.linalg.inv(np.asarray(J_E, dtype=float))
    return J_E_inv.T @ np.asarray(H, dtype=float) @ J_E_inv


def inertial_coupling(Lambda_E, m: int) -> float:
    """The largest entry of Lambda_E's off-diagonal block, each divided by the geometric mean of
    the two diagonal entries it couples: |L_ij| / sqrt(L_ii L_jj), i a task and j a null
    coordinate. Dimensionless (the blocks have different units), 0 for inertial decoupling and
    below 1 for any positive definite Lambda_E."""
    L = np.asarray(Lambda_E, dtype=float)
    d = np.sqrt(np.diag(L))
    return float(np.max(np.abs(L[:m, m:]) / np.outer(d[:m], d[m:])))


# --- Manipulability and the desired null motion (section 5) -----------------------------------


def planar_jacobian_derivatives(J):
    """dJ/dq (n, 2, n) and d2J/dq2 (n, n, 2, n) of the tip Jacobian of a planar arm whose joint
    axes are all parallel (+z), from J itself.

    Column i of J is S (p - o_i), S the 90-degree turn in the plane. Turning joint k moves p
    by J_k, and for k <= i turns p - o_i with it: dJ_i/dq_k = S J_max(i,k). Again:
    d2J_i/dq_k dq_l = S^2 J_max(i,k,l) = -J_max(i,k,l). `dJ[k]` is dJ/dq_k.
    """
    J = np.asarray(J, dtype=float)
    n = J.shape[1]
    S = np.array([[0.0, -1.0], [1.0, 0.0]])
    dJ = np.empty((n, 2, n))
    d2J = np.empty((n, n, 2, n))
    for k in range(n):
        for i in range(n):
            dJ[k][:, i] = S @ J[:, max(i, k)]
            for l in range(n):
                d2J[k, l][:, i] = -J[:, max(i, k, l)]
    return dJ, d2J


def manipulability(J) -> float:
    """m = sqrt(det(J J^T)) (Yoshikawa), m^2 for the planar arm's tip."""
    J = np.asarray(J, dtype=float)
    return float(np.sqrt(np.linalg.det(J @ J.T)))


def manipulability_gradient(J, dJ):
    """dm/dq_k = m tr((J J^T)^-1 J_k J^T), J_k = dJ/dq_k: from d det A = det A tr(A^-1 dA) with
    A = J J^T, dA = J_k J^T + J J_k^T, and m = sqrt(det A)."""
    J = np.asarray(J, dtype=float)
    A_inv = np.linalg.inv(J @ J.T)
    m = manipulability(J)
    return np.array([m * np.trace(A_inv @ Jk @ J.T) for Jk in dJ])


def manipulability_gradient_rate(J, dJ, d2J, q_dot):
    """d/dt of `manipulability_gradient` along q' (its Hessian times q'), exactly:
    g_k' = m' t_k + m tr(-A^-1 A' A^-1 J_k J^T + A^-1 (J_k' J^T + J_k J'^T)), with
    t_k = tr(A^-1 J_k J^T), J' = sum_l J_l q_l', J_k' = sum_l J_kl q_l', A' = J' J^T + J J'^T and
    m' = m sum_k t_k q_k'."""
    J, q_dot = np.asarray(J, dtype=float), np.asarray(q_dot, dtype=float)
    A_inv = np.linalg.inv(J @ J.T)
    m = manipulability(J)
    J_dot = np.tensordot(q_dot, dJ, axes=1)
    A_dot = J_dot @ J.T + J @ J_dot.T
    t = np.array([np.trace(A_inv @ Jk @ J.T) for Jk in dJ])
    m_dot = m * (t @ q_dot)
    rate = np.empty(len(dJ))
    for k, Jk in enumerate(dJ):
        Jk_dot = np.tensordot(q_dot, d2J[k], axes=1)
        rate[k] = m_dot * t[k] + m * np.trace(-A_inv @ A_dot @ A_inv @ Jk @ J.T + A_inv @ (Jk_dot @ J.T + Jk @ J_dot.T))
    return rate


def desired_null_velocity(V, H, grad_m, kappa: float):
    """x_Nd' = kappa Lambda_N^-1 V^T grad m (section 5), Lambda_N = V^T H V: the self-motion that
    climbs the manipulability m, scaled by the null inertia. The OCR'd text dropped kappa (it
    reads x_Nd' = Lambda_N^-1 V^T grad m, yet gives kappa = 100 among the null-motion
    parameters): it is read as this gain."""
    V = np.asarray(V, dtype=float)
    return kappa * np.linalg.solve(V.T @ H @ V, V.T @ grad_m)


def desired_null_acceleration(V, V_dot, H, H_dot, grad_m, grad_m_dot, kappa: float):
    """x_Nd'' = d/dt x_Nd'(q) along q', exactly (x_Nd' depends on q alone): with L = V^T H V,
    L' = V'^T H V + V^T H' V + V^T H V', x_Nd'' = kappa [L^-1 (V'^T g + V^T g') - L^-1 L' L^-1 V^T g]."""
    V, V_dot = np.asarray(V, dtype=float), np.asarray(V_dot, dtype=float)
    L = V.T @ H @ V
    L_dot = V_dot.T @ H @ V + V.T @ H_dot @ V + V.T @ H @ V_dot
    L_inv = np.linalg.inv(L)
    return kappa * (L_inv @ (V_dot.T @ grad_m + V.T @ grad_m_dot) - L_inv @ L_dot @ L_inv @ (V.T @ grad_m))


def null_space_climb(q_guess, tip_jacobian, target_m, step: float = 1.0, tol: float = 1e-10, max_steps: int = 200000):
    """The seed's initial configuration: integrates q' = (I - J^+ J) grad m (J^+ the plain
    pseudo-inverse) from `q_guess` until that self-motion stops (|q'| < `tol`, the tip within 1e-12 m of `target_m`). A term
    J^+ (target - tip) is added to each step: it is zero on the exact flow and only holds the tip
    on `target_m` against the Euler integration's drift.

    Args:
        tip_jacobian: q -> (tip position (2,), J (2 x n)) of a planar arm.
    Returns:
        (q, steps taken).
    """
    q = np.asarray(q_guess, dtype=float).copy()
    for steps in range(max_steps):
        tip, J = tip_jacobian(q)
        J_pinv = np.linalg.pinv(J)
        dJ, _ = planar_jacobian_derivatives(J)
        q_dot = (np.eye(len(q)) - J_pinv @ J) @ manipulability_gradient(J, dJ)
        miss = np.asarray(target_m) - tip
        if np.linalg.norm(q_dot) < tol and np.linalg.norm(miss) < 1e-12:
            return q, steps
        q = q + step * q_dot + J_pinv @ miss
    raise RuntimeError(f"null_space_climb: the self-motion had not stopped after {max_steps} steps")
