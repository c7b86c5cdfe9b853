"""The object's stiffness from pressing, on any arm (seed 000 eqs. 4-6, carried to n joints in
3-D), as plain functions: the joint motion that presses a located contact point along its normal,
the normal force from the external torques, and the stiffness from two held levels of the press.

An arm whose encoders read its link angles (a rigid-joint arm, the Panda) measures the point's
motion into the object itself: dx = n^T J_p dq, so the object's compliance is 1/k_o = dx / dF
with nothing of the arm in series. Seed 000's arm read its motors, across its joint springs, and
measured the combined stiffness k_i = dF / dx_cmd of the arm and the object in series, from
which k_o = k_r k_i / (k_r - k_i) (eq. 6), with the arm's own stiffness at the contact from its
joint stiffness, k_r = 1 / (n^T J_p K^-1 J_p^T n). Both are computed here: the first from the
encoders, the second from the press's command (the joint impedance's set point, K its
stiffness), so that a reader sees what the arm's compliance in series costs.
"""

import typing

import numpy as np

from tactile_drake.base.signal_layout import SignalLayout
from tactile_drake.perception.stiffness import object_stiffness_or_bound

# A press as the arm's controller makes it and the estimator reads it: the controller's phase, the
# level it holds to be measured (0 none, 1 the first, 2 the pressed one), the contact it presses
# (its link, -1 none, the point and the normal out of the link into the object, world frame, at
# the capture)
# and how far the set point has been pressed along the normal (m).
PRESS = SignalLayout("phase", "measuring", "link", ("point_W_m", 3), ("normal_W", 3), "pressed_m")


def point_jacobian(link_pose_and_jacobian, point_W) -> np.ndarray:
    """The translational Jacobian (3 x n) of the point `point_W` (m, world) fixed to a link, from
    the link's (R_WL, p_WL, J) with J = [angular; translational] of its origin (world-aligned):
    J_p = J_v - [p - o]x J_w."""
    _, origin, J = link_pose_and_jacobian
    r = np.asarray(point_W, dtype=float) - np.asarray(origin, dtype=float)
    J_w, J_v = np.asarray(J[:3]), np.asarray(J[3:])
    return J_v - np.cross(r, J_w.T).T


def press_direction_rad(jacobian, normal_W) -> np.ndarray:
    """The joint motion (rad per metre) that moves the contact point 1 m along the link's outward
    normal `normal_W`, into the object: the least-norm dq = J^+ n, scaled so that n^T J dq = 1
    (where the point cannot move straight along n, the part of its motion that does). Zeros
    where the joints cannot move the point along n at all."""
    J = np.asarray(jacobian, dtype=float)
    n = np.asarray(normal_W, dtype=float) / np.linalg.norm(normal_W)
    dq = np.linalg.pinv(J) @ n
    along = float(n @ J @ dq)
    return dq / along if along > 1e-9 else np.zeros(J.shape[1])


def normal_force_n(jacobian, normal_W, torque_nm, sigma_nm) -> typing.Tuple[float, float]:
    """The force pressing the arm's point in along -n (N, positive pressing) that best gives the
    external torques `torque_nm` = J^T F, the force free in 3-D and each joint weighted by its
    noise `sigma_nm`: (F_n, its standard deviation from the torques' noise). Free in 3-D, since a
    press's increment is not along the normal alone: the object resists across it too (friction,
    and a body held in place more stiffly across than along). So the point must be fixed: the
    press is made only where the isolator is not ambiguous."""
    J = np.asarray(jacobian, dtype=float)
    n = np.asarray(normal_W, dtype=float) / np.linalg.norm(normal_W)
    W = 1.0 / np.asarray(sigma_nm, dtype=float)
    A = W[:, None] * J.T
    covariance = np.linalg.pinv(A.T @ A)
    force = covariance @ A.T @ (W * np.asarray(torque_nm, dtype=float))
    return float(-n @ force), float(np.sqrt(max(n @ covariance @ n, 0.0)))


def arm_stiffness_at_point_n_per_m(jacobian, normal_W, joint_stiffness_nm_per_rad) -> float:
    """k_r = 1 / (n^T J K^-1 J^T n): the arm's own stiffness at the point along n, K the joints'
    stiffness (diagonal, N m/rad: each joint's spring in series with its servo, or the joint
    impedance's for a rigid joint)."""
    J = np.asarray(jacobian, dtype=float)
    n = np.asarray(normal_W, dtype=float) / np.linalg.norm(normal_W)
    arms = J.T @ n
    return float(1.0 / np.sum(arms**2 / np.asarray(joint_stiffness_nm_per_rad, dtype=float)))


# A measured compliance is reported where its relative standard error is at most this; beyond it,
# a lower bound (as seed 000's probe: `stiffness.object_stiffness_or_bound`).
MAX_RELATIVE_ERROR = 0.05
# The joint impedance's stiffness is the controller's own number, but the arm's gravity changes
# with its pose and the model's gravity is off by the model error: its share of k_r, stated.
ARM_STIFFNESS_RELATIVE_SIGMA = 0.01


def press_stiffness(jacobian, normal_W, dq_rad, dtau_nm, commanded_m: float, torque_sigma_nm, angle_sigma_rad, samples: int, joint_stiffness_nm_per_rad) -> dict:
    """The object's stiffness from two held levels of a press: `dq_rad` and `dtau_nm` the
    increments of the mean encoder angles and external torques between them (`samples` at each
    level), `commanded_m` the set point's press along n between them.

    From the encoders: dx = n^T J dq, dF the normal force's increment (`normal_force_n`), c_o =
    dx / dF with its standard error from the torques' noise over the samples and the encoders'
    resolution (`angle_sigma_rad`, uniform quantisation: not averaged by a held arm, so each
    level's reading counts once). Where that error exceeds MAX_RELATIVE_ERROR of c_o, the lower
    bound 1 / (c_o + 2 sigma) (its truth exceeds it unless the errors are two deviations out).

    From the command, seed 000's way: k_i = dF / commanded, k_r at the point
    (`arm_stiffness_at_point_n_per_m`), k_o by eq. 6 or its bound (`object_stiffness_or_bound`).

    Hand-worked: a joint at 0.5 m from the point, K = 600 N m/rad (k_r = 2400 N/m), an object of
    1000 N/m: 4 mm commanded gives dx = 4 mm k_r / (k_r + k_o) = 2.82 mm and dF = 2.82 N."""
    J = np.asarray(jacobian, dtype=float)
    n = np.asarray(normal_W, dtype=float) / np.linalg.norm(normal_W)
    n_samples = max(int(samples), 1)
    dx = float(n @ J @ np.asarray(dq_rad, dtype=float))
    dF, sigma_F1 = normal_force_n(J, n, dtau_nm, np.asarray(torque_sigma_nm, dtype=float) / np.sqrt(n_samples))
    sigma_F = np.sqrt(2.0) * sigma_F1  # two levels' means
    sigma_x = np.sqrt(2.0) * float(np.linalg.norm((J.T @ n) * np.asarray(angle_sigma_rad, dtype=float)))
    result = {"delta_x_m": dx, "delta_force_n": dF}
    if not (dF > 0.0 and dx > 0.0):
        result.update(stiffness_n_per_m=np.inf, stiffness_lower_bound=True)
    else:
        c_o = dx / dF
        sigma_c = c_o * float(np.hypot(sigma_x / dx, sigma_F / dF))
        measured = sigma_c <= MAX_RELATIVE_ERROR * c_o
        result.update(stiffness_n_per_m=1.0 / c_o if measured else 1.0 / (c_o + 2.0 * sigma_c), stiffness_lower_bound=not measured)
    k_r = arm_stiffness_at_point_n_per_m(J, n, joint_stiffness_nm_per_rad)
    result["arm_stiffness_n_per_m"] = k_r
    if dF > 0.0 and commanded_m > 0.0:
        k_i = dF / commanded_m
        k_o, bound = object_stiffness_or_bound(k_i, k_r, sigma_F / dF, ARM_STIFFNESS_RELATIVE_SIGMA, MAX_RELATIVE_ERROR)
        result.update(total_stiffness_n_per_m=k_i, stiffness_combined_n_per_m=k_o, stiffness_combined_lower_bound=bound)
    else:
        result.update(total_stiffness_n_per_m=0.0, stiffness_combined_n_per_m=np.inf, stiffness_combined_lower_bound=True)
    return result
