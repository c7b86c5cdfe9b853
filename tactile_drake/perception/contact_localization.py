"""Where on a link a contact is, from joint torques (torque-ratio localisation) or from the
intersection of successive link lines (seed 000 section III-C, eqs. 7-8): plain math."""

import numpy as np

from tactile_drake.base.vector3 import cross


def perpendicular_basis(axis):
    """Two unit vectors perpendicular to `axis` and to each other."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    b1 = cross(a, helper)
    b1 /= np.linalg.norm(b1)
    return np.column_stack([b1, cross(a, b1)])


def fit_along_link(A0, A1, b, d):
    """For each d: the least-squares force (two components in the basis perpendicular to the
    axis) for tau = A(d) f with A(d) = A0 + d A1, and the residual |A f - b|."""
    A = A0[None] + d[:, None, None] * A1[None]  # len(d) x n x 2
    AtA = np.einsum("kni,knj->kij", A, A)
    Atb = np.einsum("kni,n->ki", A, b)
    det = AtA[:, 0, 0] * AtA[:, 1, 1] - AtA[:, 0, 1] * AtA[:, 1, 0]
    det = np.where(np.abs(det) < 1e-18, 1e-18, det)
    f0 = (AtA[:, 1, 1] * Atb[:, 0] - AtA[:, 0, 1] * Atb[:, 1]) / det
    f1 = (AtA[:, 0, 0] * Atb[:, 1] - AtA[:, 1, 0] * Atb[:, 0]) / det
    residual = np.linalg.norm(np.einsum("kni,ki->kn", A, np.column_stack([f0, f1])) - b, axis=1)
    return residual, f0, f1


def _mul(a, b):
    """The product of two polynomials given as ascending coefficient lists (plain floats: for
    these few coefficients numpy's per-call cost is larger than the arithmetic)."""
    out = [0.0] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def _add(a, b, scale=1.0):
    """a + scale * b, ascending coefficient lists."""
    out = list(a) + [0.0] * max(0, len(b) - len(a))
    for i, y in enumerate(b):
        out[i] += scale * y
    return out


def _derivative(a):
    return [i * x for i, x in enumerate(a)][1:]


def _value(a, x):
    total = 0.0
    for c in reversed(a):
        total = total * x + c
    return total


def fit_polynomials(A0, A1, b):
    """For A(d) = A0 + d A1 (n x 2) and the least-squares f of A f = b at each d:
    H(d) = A^T A = P + d Q + d^2 R and g(d) = A^T b = u + d v, and with them D = det H and
    N = g^T adj(H) g, each of degree 4, so that |A f - b|^2 = b.b - N(d) / D(d) and
    f = adj(H) g / D. Returns (H as [[h00, h01], h11] coefficient lists, g0, g1, N, D)."""
    P, R = A0.T @ A0, A1.T @ A1
    Q = A0.T @ A1 + A1.T @ A0
    u, v = A0.T @ b, A1.T @ b
    h00, h01, h11 = ([float(P[i, j]), float(Q[i, j]), float(R[i, j])] for i, j in ((0, 0), (0, 1), (1, 1)))
    g0, g1 = [float(u[0]), float(v[0])], [float(u[1]), float(v[1])]
    D = _add(_mul(h00, h11), _mul(h01, h01), -1.0)
    N = _add(_add(_mul(_mul(g0, g0), h11), _mul(_mul(g0, g1), h01), -2.0), _mul(_mul(g1, g1), h00))
    return (h00, h01, h11), g0, g1, N, D


def stationary_distances_m(N, D) -> np.ndarray:
    """The real d where N / D is stationary: the roots of N' D - N D'. Its d^7 terms cancel
    (4 N_4 D_4 - 4 N_4 D_4), so it is of degree 6; its roots are the eigenvalues of its
    companion matrix."""
    S = _add(_mul(_derivative(N), D), _mul(N, _derivative(D)), -1.0)[:7]
    while len(S) > 1 and S[-1] == 0.0:
        S.pop()
    if len(S) < 2:
        return np.zeros(0)
    k = len(S) - 1
    companion = np.zeros((k, k))
    companion[1:, :-1] = np.eye(k - 1)
    companion[:, -1] = -np.asarray(S[:-1]) / S[-1]
    roots = np.linalg.eigvals(companion)
    return roots.real[np.abs(roots.imag) <= 1e-9 * np.maximum(1.0, np.abs(roots.real))]


def locate_on_link(external_torque_nm, jacobian_at_0, jacobian_at_1, axis_W, length_m, weights=None):
    """The point on a link's axis, and the force perpendicular to the axis, that best explain the
    external joint torques: tau_ext = J(d)^T F, with J(d) = J0 + d (J1 - J0) the translational
    Jacobian of the axis point d metres along the link (linear in d), F perpendicular to the axis.
    For a contact force along the surface normal, a point on the axis and the surface point it
    covers have the same moment, so d is the contact's distance along the link.

    d is found in closed form: with the force fitted by least squares at each d, the residual is
    b.b - N(d) / D(d) (`fit_polynomials`), least at an end of the link or where N / D is
    stationary (`stationary_distances_m`, the real roots of a degree-6 polynomial). The best of
    the ends and the roots between them is the global best over [0, length]: no grid.

    Args:
        external_torque_nm: tau_ext, one per joint.
        jacobian_at_0, jacobian_at_1: J (3 x n) of the axis points at d = 0 and d = 1 m.
        axis_W: the link's unit axis direction (from its joint toward its end).
        length_m: the link's length; d is searched in [0, length].
        weights: per-joint weights of the fit (e.g. 1 / sensor full scale).
    Returns:
        (d in m, F in N as a 3-vector, relative residual |W (J^T F - tau)| / |W tau|).
    """
    tau = np.asarray(external_torque_nm, dtype=float)
    w = np.ones_like(tau) if weights is None else np.asarray(weights, dtype=float)
    B = perpendicular_basis(axis_W)
    A0 = (jacobian_at_0.T @ B) * w[:, None]  # n x 2
    A1 = ((jacobian_at_1 - jacobian_at_0).T @ B) * w[:, None]
    b = tau * w
    (h00, h01, h11), g0, g1, N, D = fit_polynomials(A0, A1, b)
    bb = float(b @ b)
    best_d, best_r2 = 0.0, np.inf
    for d in [0.0, float(length_m), *(float(r) for r in stationary_distances_m(N, D) if 0.0 < r < length_m)]:
        det = _value(D, d)
        r2 = bb - _value(N, d) / det if abs(det) >= 1e-18 else bb
        if r2 < best_r2:
            best_d, best_r2 = d, r2
    d = best_d
    a00, a01, a11, c0, c1 = _value(h00, d), _value(h01, d), _value(h11, d), _value(g0, d), _value(g1, d)
    det = a00 * a11 - a01 * a01
    det = det if abs(det) >= 1e-18 else 1e-18
    f = np.array([(a11 * c0 - a01 * c1) / det, (a00 * c1 - a01 * c0) / det])
    residual = float(np.linalg.norm((A0 + d * A1) @ f - b))
    return d, B @ f, residual / max(np.sqrt(bb), 1e-12)


def force_at_point(external_torque_nm, jacobian, weights=None):
    """The force at a known point (a rounded tip's centre) that best explains the external
    torques, tau_ext = J^T F, by weighted least squares: (F in N as a 3-vector, relative residual).

    With two joints in the plane of motion and two unknowns in it, a force at the tip and a force
    normal to the link further in explain the same torques (both fit exactly): which one is true
    is a modelling choice (see is_tip_contact)."""
    tau = np.asarray(external_torque_nm, dtype=float)
    w = np.ones_like(tau) if weights is None else np.asarray(weights, dtype=float)
    A = np.asarray(jacobian, dtype=float).T * w[:, None]
    # A direction the joints hardly feel (out of a planar arm's plane) is left at zero rather
    # than read from the sensors' noise: singular values under 5 % of the largest are cut.
    force = np.linalg.lstsq(A, tau * w, rcond=0.05)[0]
    return force, float(np.linalg.norm(A @ force - tau * w) / max(np.linalg.norm(tau * w), 1e-12))


def is_tip_contact(side_distance_m, tip_force_n, axis_W, length_m, margin_m: float = 1e-3) -> bool:
    """Whether a contact is on the link's rounded tip rather than its side: the side model
    (force normal to the link, `locate_on_link`) puts it at the link's end, where it stops
    (within `margin_m`), and the force the tip model finds pushes the tip back or across, not
    pulls it on (F . axis <= 0).

    A force F at the tip (distance d = the link's length) reads, on the side model, as a normal
    force at d' = d F_n / (F_n - F_a tan(theta_4)), with F_n its part along y x axis, F_a its part
    along the axis and theta_4 the elbow angle (`side_reading_of_tip_force_m`). For many poses
    with the forearm pointing down, d' lies beyond the end (or behind the elbow), and the side
    model stops at the end: the tip is recognised. Where 0 < d' < d the same torques are those of
    a normal force at d', and it is not: two joint torques cannot tell the two apart.
    """
    return side_distance_m >= length_m - margin_m and float(np.asarray(tip_force_n) @ np.asarray(axis_W)) <= 0.0


def side_reading_of_tip_force_m(length_m, normal_force_n, axial_force_n, elbow_angle_rad):
    """Where the side model (a normal force on the forearm's axis) puts a force at the forearm's
    tip in the planar case: d' = L F_n / (F_n - F_a tan(theta_4)) (see is_tip_contact)."""
    return length_m * normal_force_n / (normal_force_n - axial_force_n * np.tan(elbow_angle_rad))


def planar_contact_distance_m(tau_shoulder_nm, tau_elbow_nm, elbow_angle_rad, upper_arm_length_m):
    """The planar special case (joints 1 and 4 in one plane, force normal to the forearm):
    tau_4 = F d and tau_1 = F (d + L1 cos(theta_4)), so d = L1 cos(theta_4) tau_4 / (tau_1 - tau_4)."""
    return upper_arm_length_m * np.cos(elbow_angle_rad) * tau_elbow_nm / (tau_shoulder_nm - tau_elbow_nm)


def line_intersection(p1, u1, p2, u2):
    """The point nearest to two lines p + s u (their intersection when they meet), and the
    lines' distance apart there; for nearly parallel lines, None."""
    u1 = np.asarray(u1, dtype=float) / np.linalg.norm(u1)
    u2 = np.asarray(u2, dtype=float) / np.linalg.norm(u2)
    w = np.asarray(p1, dtype=float) - np.asarray(p2, dtype=float)
    b = u1 @ u2
    denominator = 1.0 - b * b
    if denominator < 1e-12:
        return None
    s = (b * (u2 @ w) - (u1 @ w)) / denominator
    t = ((u2 @ w) - b * (u1 @ w)) / denominator
    q1, q2 = p1 + s * u1, p2 + t * u2
    return (q1 + q2) / 2.0, float(np.linalg.norm(q1 - q2))


def meeting_point_of_lines(origins, axes):
    """The point nearest to several lines p_i + s u_i in the least-squares sense, and the root
    mean square of its distances to them: with P_i = I - u_i u_i^T the projection across line i,
    (sum P_i) x = sum P_i p_i. Lines that meet give their meeting point and 0. None where the
    lines are (nearly) parallel, so that sum P_i cannot pin the point along them.

    Where each line's offset carries a jitter sigma, two lines a turn phi apart meet sigma sqrt(2)
    / sin(phi) off along them; K lines spread evenly over a turn Phi meet about sigma sqrt(12 / K)
    / Phi off: 16 lines over 8 degrees, 6 sigma, against 41 sigma for a pair 2 degrees apart."""
    u = np.asarray(axes, dtype=float)
    u = u / np.linalg.norm(u, axis=1, keepdims=True)
    p = np.asarray(origins, dtype=float)
    projections = np.eye(3)[None] - u[:, :, None] * u[:, None, :]
    A = projections.sum(axis=0)
    if np.linalg.cond(A) > 1e8:
        return None
    x = np.linalg.solve(A, np.einsum("kij,kj->i", projections, p))
    gaps = np.einsum("kij,kj->ki", projections, x[None] - p)
    return x, float(np.sqrt(np.mean(np.sum(gaps**2, axis=1))))


def torque_increment_nm(external_torques_nm, regressor, span):
    """The change of every joint's external torque over a rise of contact force, free of the
    torques' offsets: each joint's torque regressed on a common, noise-free `regressor` (the
    measuring joint's motor angle, say), slope times `span` (the regressor's change to report).

    A contact force F(t) on a point of fixed Jacobian gives tau_ext(t) = g F(t) + b, with g = J^T n
    and b the estimate's offset: the non-linearity of a sensor loaded by gravity, the gravity
    model's error, the tare. The offset is a few hundredths of a newton-metre at the shoulder
    (its sensor carries the arm's weight), 2-6 % of the torque the window's 1-3 N give there, and
    it moves the torque-ratio distance by millimetres; the increments have none of it. Whatever
    F's shape against the regressor, every joint's least-squares slope is g_j times the same
    factor, so the slopes' ratios are g's.

    Args:
        external_torques_nm: k x n, the samples of one rise.
        regressor: k samples of the common variable.
        span: the regressor's change over which the increment is reported.
    Returns:
        the n-vector of torque increments, or None for fewer than 3 samples or a constant regressor.
    """
    tau = np.asarray(external_torques_nm, dtype=float)
    x = np.asarray(regressor, dtype=float)
    if len(x) < 3:
        return None
    x = x - x.mean()
    spread = float(x @ x)
    if spread <= 0.0:
        return None
    return (x @ (tau - tau.mean(axis=0))) / spread * span
