"""The contact estimator's math, as plain functions (seed 000 section III-B, eqs. 2-6): where on
the forearm a contact is and what force it carries, from the external torques and the forearm's
Jacobians and line; when the probe's samples have passed the upper torque level often enough to
estimate; and the object's stiffness from those samples. The system that gathers the samples and
holds the estimate is `tactile_drake.perception.contact_estimator.ContactEstimator`; nothing here
reads a plant or a port.
"""

from typing import NamedTuple

import numpy as np

from tactile_drake.base.signal_layout import SignalLayout
from tactile_drake.perception.contact_localization import force_at_point, is_tip_contact, locate_on_link, torque_increment_nm
from tactile_drake.perception.stiffness import (
    angle_at_torque,
    arm_contact_stiffness_n_per_m,
    compliance_relative_sigma,
    fit_contact_law,
    indentation_m,
    law_through_secant,
    object_stiffness_or_bound,
    total_stiffness_n_per_m,
)

# The estimate vector, the contact estimator's output.
ESTIMATE = SignalLayout(
    "done",  # 1 once the torque has passed the upper level and the estimate is made
    "contact_distance_m",  # P_C: from the elbow along the forearm
    "contact_point_x_m",
    "contact_point_y_m",
    "contact_point_z_m",  # the contact point on the forearm's surface, world frame
    "total_stiffness_n_per_m",  # k_i, eq. (4)
    "arm_stiffness_n_per_m",  # k_r at this contact
    "object_stiffness_n_per_m",  # k_o, eq. (6)
    "dangerous",  # 1 if k_o >= the danger threshold
    "delta_theta_rad",
    "delta_tau_nm",
    "contact_law_coefficient",  # c of F = c delta^n (N/m^n), 0 without a fit
    "contact_law_exponent",  # n
    # 1 where the object's compliance is too small for the sensors and the arm model to resolve:
    # object_stiffness_n_per_m is then a lower bound (stiffness.object_stiffness_or_bound)
    "stiffness_lower_bound",
)

# The estimate is made once this many samples in a row have passed the upper level.
SAMPLES_ABOVE_UPPER_LEVEL = 5


def indentation_from_estimate_m(force_n, estimate) -> float:
    """How far the object is pressed in at `force_n` (N), by the estimate's fitted contact law
    F = c delta^n, else F / k_o; 0 for a rigid object or before the estimate."""
    c, n = estimate[ESTIMATE["contact_law_coefficient"]], estimate[ESTIMATE["contact_law_exponent"]]
    if c > 0 and n > 0:
        return indentation_m(force_n, c, n)
    k_o = estimate[ESTIMATE["object_stiffness_n_per_m"]]
    return force_n / k_o if np.isfinite(k_o) and k_o > 0 else 0.0


class ForearmContact(NamedTuple):
    """A contact on the forearm, as the torques place it (`locate_forearm_contact`)."""

    distance_m: float  # P_C, from the elbow along the axis; the forearm's length on the rounded tip
    force_n: np.ndarray  # the force on the arm (world frame), N
    point_m: np.ndarray  # the contact point on the forearm's surface (world frame)
    jacobian: np.ndarray  # the translational Jacobian (3 x n) of the axis point at P_C
    residual: float  # the fit's relative residual, |W (J^T F - tau)| / |W tau|
    on_tip: bool  # on the rounded tip (`is_tip_contact`), the force free in direction


def locate_forearm_contact(external_torque_nm, jacobian_at_0, jacobian_at_1, elbow_m, tip_m, length_m, radius_m, weights=None) -> ForearmContact:
    """Where on the forearm a contact is, and its force, from the external torques by torque
    ratio (seed 000 III-B): `locate_on_link` on the forearm's side; where that stops at the end
    and the tip model's force pushes the tip back or across (`is_tip_contact`), on the rounded
    tip, P_C the forearm's length (the tip's centre) and the force free in direction.

    Args:
        external_torque_nm: tau_ext, one per joint.
        jacobian_at_0, jacobian_at_1: the translational Jacobians (3 x n) of the forearm's axis
            points 0 and 1 m from the elbow, at the link angles.
        elbow_m, tip_m: the forearm's axis in the world (the elbow's and the tip's positions).
        length_m, radius_m: the forearm's length and radius.
        weights: per-joint weights of the fit (1 / each sensor's full scale).
    """
    J0, J1 = jacobian_at_0, jacobian_at_1
    axis = (tip_m - elbow_m) / np.linalg.norm(tip_m - elbow_m)
    d, force, residual = locate_on_link(external_torque_nm, J0, J1, axis, length_m, weights)
    on_tip = False
    if d >= length_m - 1e-3:
        J_tip = J0 + length_m * (J1 - J0)
        tip_force, tip_residual = force_at_point(external_torque_nm, J_tip, weights)
        if is_tip_contact(d, tip_force, axis, length_m):
            d, force, residual, on_tip = length_m, tip_force, tip_residual, True
    direction = force / max(np.linalg.norm(force), 1e-12)
    # The force pushes the arm away from the object: the object lies on the other side.
    point = elbow_m + d * axis - radius_m * direction
    return ForearmContact(d, force, point, J0 + d * (J1 - J0), residual, on_tip)


def samples_above_upper_level(count: int, distance_m, resisting_nm, lever_m, residual, on_tip, length_m, upper_force_n) -> int:
    """The run of probe samples in a row past the upper level F_hi * lever with a plausible,
    well-fitting contact (more than 10 mm from the elbow and 5 mm short of the tip, or on the
    tip; the fit's relative residual under 0.2): `count` + 1 for such a sample, else 0."""
    plausible = (0.01 < distance_m < length_m - 0.005 or on_tip) and residual < 0.2
    return count + 1 if plausible and resisting_nm >= upper_force_n * lever_m else 0


def estimate_after_samples(count: int, rows, forearm, params, half_thickness_m, weights=None):
    """The ESTIMATE vector once `count` samples in a row have passed the upper level
    (SAMPLES_ABOVE_UPPER_LEVEL; `samples_above_upper_level`), else None; None too if a level is
    missed (`estimate_from_samples`).

    The contact's place and the force's direction come from the torques' increments over the
    window between the two levels (`torque_increment_nm`, each joint's torque regressed on the
    measuring joint's motor angle), located as any torques are (`locate_forearm_contact`). The
    increments carry none of the estimate's offset, which the absolute torques do: the
    non-linearity of a sensor that carries the arm's weight and the tare's error, 0.02-0.03 Nm at
    the shoulder, which had put P_C 2-4 mm too far out, and k_i, as 1 / P_C^2, 4-9 % low. Where
    the window holds too few samples, the last sample's torques stand in.

    Args:
        rows: the probe's samples, (motor angle rad, resisting torque Nm, P_C m, lever m, then
            every joint's external torque Nm) each.
        forearm: (J0, J1, elbow, tip, length, radius) at this sample's link angles: the
            translational Jacobians (3 x n) of the axis points 0 and 1 m from the elbow, the
            axis's ends in the world and the forearm's size (see `locate_forearm_contact`).
        params: the estimator's StiffnessProbeParams.
        half_thickness_m: the forearm's radius, h of eqs. 2-3.
        weights: per-joint weights of the localisation (1 / each sensor's full scale).
    """
    if count < SAMPLES_ABOVE_UPPER_LEVEL:
        return None
    rows = np.asarray(rows)
    angles, resisting, levers = rows[:, 0], rows[:, 1], rows[:, 3]
    torques = rows[:, 4:]
    lo, hi = params.force_window_n
    window = (resisting >= lo * levers) & (resisting <= hi * levers)
    J0, J1, elbow, tip, length, radius = forearm
    # Signed: the increments from the window's first sample to its last, the way the force grows.
    span = float(angles[window][-1] - angles[window][0]) if window.any() else 0.0
    increment = torque_increment_nm(torques[window], angles[window], span) if window.sum() >= 3 else None
    contact = locate_forearm_contact(torques[-1] if increment is None else increment, J0, J1, elbow, tip, length, radius, weights)
    direction = contact.force_n / max(np.linalg.norm(contact.force_n), 1e-12)
    moment_arms = contact.jacobian.T @ direction
    result = estimate_from_samples(angles, resisting, contact.distance_m, moment_arms, params, half_thickness_m, int(window.sum()))
    if result is None:
        return None
    estimate = np.zeros(ESTIMATE.size)
    for name, value in result.items():
        estimate[ESTIMATE[name]] = value
    estimate[ESTIMATE["contact_point_x_m"] : ESTIMATE["contact_point_z_m"] + 1] = contact.point_m
    estimate[ESTIMATE["done"]] = 1.0
    return estimate


def estimate_from_samples(motor_angle_rad, resisting_torque_nm, distance_m, moment_arms_m, params, half_thickness_m, window_samples=None):
    """Eqs. (2)-(6) on one rise of torque: d_theta and d_tau between the torque levels F * P_C,
    k_i (eq. 4), k_r from the arm's model (1 / k_r = sum_i arm_i^2 / k_i, times the params'
    scale), k_o (eq. 6) or, where the object's compliance is too small to resolve, a lower bound
    (`object_stiffness_or_bound`: the sensor's noise and quantisation over the window's samples,
    `window_samples`, half of them near each level, and the arm model's stated uncertainty);
    a lower bound is classed dangerous.

    The measuring joint's lever is its moment arm along the force, |J_j^T n|: P_C for a force
    normal to the link (the seed's case), less for an oblique force on the rounded tip, where
    the joint's turn moves the contact along n by lever * d_theta and d_tau = lever * d_F.
    `params` is the estimator's StiffnessProbeParams.
    Returns a dict of ESTIMATE fields (without the contact point), or None if a level is missed."""
    lever = abs(float(moment_arms_m[params.joint]))
    lo, hi = (f * lever for f in params.force_window_n)
    half_width = params.level_half_width_fraction * (hi - lo)
    theta_lo = angle_at_torque(motor_angle_rad, resisting_torque_nm, lo, half_width)
    theta_hi = angle_at_torque(motor_angle_rad, resisting_torque_nm, hi, half_width)
    if theta_lo is None or theta_hi is None:
        return None
    delta_theta, delta_tau = abs(theta_hi - theta_lo), hi - lo
    k_i = total_stiffness_n_per_m(delta_tau, delta_theta, lever, half_thickness_m)
    k_r = params.arm_stiffness_scale * arm_contact_stiffness_n_per_m(moment_arms_m, params.joint_stiffness_nm_per_rad)
    # Each level's band spans 2 x the half-width fraction of d_tau: that share of the window's samples.
    band_samples = (len(motor_angle_rad) if window_samples is None else window_samples) * 2.0 * params.level_half_width_fraction
    measured_sigma = compliance_relative_sigma(delta_tau, params.torque_sigma_nm, band_samples)
    k_o, lower_bound = object_stiffness_or_bound(k_i, k_r, measured_sigma, params.arm_stiffness_relative_sigma, params.max_relative_error)
    # The contact law's exponent from the whole rise, its coefficient through the secant k_o.
    law = fit_contact_law(motor_angle_rad, np.asarray(resisting_torque_nm) / lever, lever, k_r)
    exponent = law[1] if law and not lower_bound else 0.0
    return {
        "contact_law_coefficient": law_through_secant(k_o, exponent, params.force_window_n) if exponent else 0.0,
        "contact_law_exponent": exponent,
        "contact_distance_m": distance_m,
        "total_stiffness_n_per_m": k_i,
        "arm_stiffness_n_per_m": k_r,
        "object_stiffness_n_per_m": k_o,
        "dangerous": float(lower_bound or k_o >= params.danger_threshold_n_per_m),
        "stiffness_lower_bound": float(lower_bound),
        "delta_theta_rad": delta_theta,
        "delta_tau_nm": delta_tau,
    }
