"""Where on a link a single contact is, and its force, from the external joint torques alone.

A contact at p on link k with force F (world frame) gives tau_ext = J_p^T F, J_p the (3 x n)
Jacobian of the point p on link k, whose columns beyond joint k are zero. The unknowns are the
point's 2 surface coordinates and the 3-D force; the data are the k + 1 torques of the joints up
to the link. So a link with fewer than 5 joints before it cannot be isolated in general: many
surface points explain its torques equally well.

Method (`isolate`), a least-squares search over the link's own surface (`perception.link_surface`):
for each candidate point with outward normal n, the force is fitted in the friction cone pushing
in (F = sum_i lambda_i d_i, lambda >= 0, d_i the cone's edges about -n), by non-negative least
squares on the torques weighted by each joint's noise. The candidates whose weighted residual is
within `ambiguity_margin` of the least (a chi-square margin on the k + 1 weighted torques) are
the candidate set; where they spread over more than `ambiguity_spread_m`, the estimate says so
(`ambiguous`) and gives the set, not one confident wrong point. A search over points rather than
a particle filter: the surface is small (a few thousand points), the data a single steady sample,
and the search's answer, its whole residual map, is what the ambiguity flag needs.
"""

import dataclasses

import numpy as np
from scipy.optimize import nnls

# The friction cone's edges: this many, about the inward normal.
CONE_EDGES = 8


def cone_edges(normal, mu: float, count: int = CONE_EDGES) -> np.ndarray:
    """(count, 3) unit edges of the polyhedral friction cone about -normal (a push into the
    surface), half-angle atan(mu)."""
    n = -np.asarray(normal, dtype=float) / np.linalg.norm(normal)
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    angles = 2.0 * np.pi * np.arange(count) / count
    edges = n[None, :] + mu * (np.cos(angles)[:, None] * t1 + np.sin(angles)[:, None] * t2)
    return edges / np.linalg.norm(edges, axis=1, keepdims=True)


# The fit's prior on the force's size: a force of this many newtons costs as much as one noise
# deviation on one joint. Without it a point whose lever on the joints is nearly zero (near an
# axis) explains any torque with an absurd force.
FORCE_SCALE_N = 100.0


def fit_force_in_cone(jacobian_T, torque, edges, weights, force_scale_n: float = FORCE_SCALE_N):
    """The force F in the cone spanned by `edges` that best gives `torque` = J^T F, each joint's
    error divided by its `weights` (noise), with the prior |lambda| / `force_scale_n` on the
    edges' coefficients: (F (3), the weighted torque residual's squared norm, prior apart)."""
    W = 1.0 / np.asarray(weights, dtype=float)
    A = (W[:, None] * np.asarray(jacobian_T)) @ np.asarray(edges).T
    b = W * np.asarray(torque)
    prior = np.eye(A.shape[1]) / force_scale_n
    lam, _ = nnls(np.vstack([A, prior]), np.concatenate([b, np.zeros(A.shape[1])]), maxiter=200)
    return np.asarray(edges).T @ lam, float(np.sum((A @ lam - b) ** 2))


@dataclasses.dataclass(frozen=True)
class Isolation:
    """One isolation's answer, in the world frame."""

    point_W: np.ndarray  # the best candidate (m)
    normal_W: np.ndarray  # the link's outward normal there
    force_W: np.ndarray  # its fitted force on the arm (N)
    residual: float  # its weighted squared residual
    candidates_W: np.ndarray  # (M, 3) the candidate set
    spread_m: float  # the candidate set's largest distance from the best point
    ambiguous: bool


def unconstrained_residuals(jacobians_T, torque, weights) -> np.ndarray:
    """Each candidate's weighted squared residual with its force free of the cone (least squares
    over all of R^3): a lower bound of its residual in the cone."""
    W = 1.0 / np.asarray(weights, dtype=float)
    A = W[None, :, None] * np.asarray(jacobians_T)  # (N, n, 3)
    b = W * np.asarray(torque, dtype=float)
    AtA = np.einsum("kni,knj->kij", A, A)
    Atb = np.einsum("kni,n->ki", A, b)
    F = np.einsum("kij,kj->ki", np.linalg.pinv(AtA, hermitian=True), Atb)
    return np.maximum(b @ b - np.einsum("ki,ki->k", Atb, F), 0.0)


def isolate(points_W, normals_W, jacobians_T, torque, weights, mu: float = 0.5, ambiguity_margin: float | None = None, ambiguity_spread_m: float = 0.02) -> Isolation:
    """The least-squares search (module docstring) over candidate points `points_W` (N, 3) with
    outward normals `normals_W`, `jacobians_T` (N, n, 3) the transposed point Jacobians on the
    joints up to the link, `torque` (n) their external torques and `weights` (n) their noise.
    `ambiguity_margin` defaults to 2 (n + 4): the weighted residual's expected size for n
    torques plus a margin for the force's and the point's own errors.

    Exact and quick: the cone's fit runs on the candidates in the order of their unconstrained
    residual, a lower bound of the cone's, and stops where that bound exceeds the best residual
    found plus the margin (no candidate beyond can join the set)."""
    torque = np.asarray(torque, dtype=float)
    n = len(torque)
    margin = 2.0 * (n + 4) if ambiguity_margin is None else ambiguity_margin
    points_W, normals_W = np.asarray(points_W), np.asarray(normals_W)
    bounds = unconstrained_residuals(jacobians_T, torque, weights)
    best_residual, best, fitted = np.inf, None, {}
    for i in np.argsort(bounds):
        if bounds[i] > best_residual + margin:
            break
        force, residual = fit_force_in_cone(jacobians_T[i], torque, cone_edges(normals_W[i], mu), weights)
        fitted[int(i)] = (force, residual)
        if residual < best_residual:
            best_residual, best = residual, int(i)
    chosen = [i for i, (_, residual) in fitted.items() if residual <= best_residual + margin]
    candidates = points_W[chosen]
    spread = float(np.max(np.linalg.norm(candidates - points_W[best], axis=1)))
    return Isolation(points_W[best], normals_W[best], fitted[best][0], float(best_residual), candidates, spread, spread > ambiguity_spread_m)
