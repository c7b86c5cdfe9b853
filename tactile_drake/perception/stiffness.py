"""Object stiffness from joint angle and torque increments: seed 000, eqs. (2)-(6), as plain math.

Re-derived (the OCR'd text keeps the symbols here, but the worked numbers pin down the inputs):
a contact at distance P_C from the joint along the link, on its surface h (half the link's
thickness) off the axis, moves on a circle of radius r = sqrt(P_C^2 + h^2) (eq. 3's r_i). Turning
by d_theta moves it r d_theta perpendicular to the radius; the component along the contact normal
(perpendicular to the link) is r d_theta cos(phi), phi = arctan(h / P_C) (eq. 2), so
delta = r cos(phi) d_theta = P_C d_theta (eq. 3). The normal force that the torque increment
d_tau balances acts on the lever P_C: F = d_tau / P_C. Hence (eq. 4)

    k = F / delta = d_tau / (P_C d_theta r cos(phi)) = d_tau / (P_C^2 d_theta).

The object and the arm's own compliance are springs in series (eq. 5): 1/k = 1/k_o + 1/k_r, so
k_o = k_r k / (k_r - k) (eq. 6), with k_r the total stiffness measured on aluminium (k_o ~ inf).

Check against the seed: its k_r from d_tau = 0.0293 Nm, d_theta = 2.758e-4 rad, P_C = 0.175 m
gives 3468.7 N/m with r cos(phi) = P_C exactly (3468.6 printed; the rounded r = 0.1776 m and
cos(phi) = 0.986 give 3466.6). Table II's k_i follow from Table I with P_C = 0.170 m, except
wood: its Table I row gives 2631 N/m against Table II's 2469.04 (Table II is self-consistent
through eq. (6); a Table I d_theta of 4.09e-4 rad instead of 3.84e-4 would fit).

The estimator system that measures d_theta and d_tau between two torque levels comes with the
perception work; these are its formulas.
"""

import numpy as np


def contact_angle_rad(contact_distance_m, half_thickness_m):
    """phi = arctan(h / P_C), eq. (2)."""
    return np.arctan2(half_thickness_m, contact_distance_m)


def contact_radius_m(contact_distance_m, half_thickness_m):
    """r = sqrt(P_C^2 + h^2): the radius of the contact point's circle about the joint."""
    return np.hypot(contact_distance_m, half_thickness_m)


def normal_deformation_m(delta_theta_rad, contact_distance_m, half_thickness_m):
    """delta = d_theta r cos(phi), eq. (3); equal to P_C d_theta."""
    r = contact_radius_m(contact_distance_m, half_thickness_m)
    return delta_theta_rad * r * np.cos(contact_angle_rad(contact_distance_m, half_thickness_m))


def total_stiffness_n_per_m(delta_tau_nm, delta_theta_rad, contact_distance_m, half_thickness_m):
    """k_i = d_tau / (P_C d_theta r cos(phi)), eq. (4): object and arm in series."""
    force_n = delta_tau_nm / contact_distance_m
    return force_n / normal_deformation_m(delta_theta_rad, contact_distance_m, half_thickness_m)


def object_stiffness_n_per_m(total_stiffness, arm_stiffness):
    """k_o = k_r k_i / (k_r - k_i), eq. (6). Infinite where k_i reaches k_r (a rigid object)."""
    k, k_r = np.asarray(total_stiffness, dtype=float), float(arm_stiffness)
    with np.errstate(divide="ignore"):
        return np.where(k < k_r, k_r * k / (k_r - k), np.inf)


def angle_at_torque(angle_rad, torque_nm, level_nm, half_width_nm):
    """The angle at which the rising torque reaches `level_nm`: a least-squares line of angle
    against torque through the samples within `half_width_nm` of the level, which averages out
    the sensor's noise and quantisation. The samples are those of one rise (the estimator stops
    collecting at the upper level). None if the torque never reaches the level."""
    angle_rad, torque_nm = np.asarray(angle_rad), np.asarray(torque_nm)
    reached = np.flatnonzero(torque_nm >= level_nm)
    if len(reached) == 0:
        return None
    near = np.abs(torque_nm - level_nm) <= half_width_nm
    if near.sum() < 3 or np.ptp(torque_nm[near]) < 1e-9:
        return float(angle_rad[reached[0]])
    slope, intercept = np.polyfit(torque_nm[near], angle_rad[near], 1)
    return float(slope * level_nm + intercept)


def arm_contact_stiffness_n_per_m(moment_arms_m, joint_stiffness_nm_per_rad):
    """k_r: the arm's own stiffness along the contact force, from each joint's moment arm
    (J_i^T F / |F|) and its stiffness: 1/k_r = sum_i arm_i^2 / k_i. For the joint whose motor
    angle measures d_theta, k_i is its spring member; for the others, their spring in series with
    their motor's position loop."""
    arms = np.asarray(moment_arms_m, dtype=float)
    return 1.0 / np.sum(arms**2 / np.asarray(joint_stiffness_nm_per_rad, dtype=float))


# A hydroelastic object's pressure grows linearly with depth below its surface, p = E d / h, and
# the force is the pressure integrated over the part of the rigid forearm's surface inside it.
# Pressed in by delta: a flat on a face, F = E A delta / h (n = 1); the forearm (radius R, length
# L) along a face, F = (4/3) sqrt(2 R) E L delta^1.5 / h; a sphere, or the forearm across a log,
# F = pi R E delta^2 / h (n = 2); the forearm across a box's 90-degree edge, each slice along the
# edge a flat chord of length 2 d_y in the wedge at depth d_y = delta - y^2 / (2 R), carrying
# E d_y^2 / (sqrt(2) h), so F = (16/15) sqrt(R) E delta^2.5 / h (n = 2.5); a point into a corner,
# n = 3. One rise from the flag on does not pin n: it trades off against theta_0, and the fit
# ends on its bound for every object (measured with the bound at 3, from sponge to aluminium).
# The bound is therefore a prior, the law of the forearm's commonest contact: across a round
# object (a log, a post), n = 2 by the derivation above. A box's edge (n = 2.5) or a corner (3)
# is pressed in further than the prior says at forces above the window's (the sponge box's
# forearm sinks 29.5 mm at 2 N where the law says 18.6 mm): the summary's raw contact points
# show that error (contact_points_error_max_m), which the prior does not hide.
MAX_CONTACT_EXPONENT = 2.0


def fit_contact_law(motor_angle_rad, force_n, lever_m, arm_stiffness_n_per_m, min_force_n: float = 0.2):
    """The object's force-indentation law F = c delta^n from one rise of force at constant
    joint velocity, for the indentation at forces other than the two levels (a hydroelastic
    contact stiffens as it deepens: n = 1.5-2, so F / k_o misjudges it). The joint angle is
    theta = theta_0 + (delta(F) + F / k_r) / lever, with delta(F) = (F / c)^(1/n): theta_0 (the
    first touch), c and n by least squares on the samples above `min_force_n`, with n kept
    between 1 (a flat) and MAX_CONTACT_EXPONENT: from the flag on, the samples seldom hold the
    first touch, and n trades off against theta_0 (see MAX_CONTACT_EXPONENT: the bound is a prior).

    Returns (c in N/m^n, n); None with too few samples or no fit."""
    from scipy.optimize import least_squares

    theta, force = np.asarray(motor_angle_rad, dtype=float), np.asarray(force_n, dtype=float)
    use = force >= min_force_n
    if use.sum() < 10 or not np.isfinite(arm_stiffness_n_per_m):
        return None
    theta, force = theta[use], force[use]
    sign = np.sign(theta[-1] - theta[0]) or 1.0
    compliance = 1.0 / arm_stiffness_n_per_m

    def residual(x):
        theta0, log_c, n = x
        delta = (force / np.exp(log_c)) ** (1.0 / n)
        return (theta0 + sign * (delta + force * compliance) / lever_m - theta) * lever_m * 1e3  # mm

    # Start from a linear law through the secant.
    k0 = max((force[-1] - force[0]) / max(abs(theta[-1] - theta[0]) * lever_m - (force[-1] - force[0]) * compliance, 1e-6), 1.0)
    x0 = [theta[0] - sign * (force[0] / k0 + force[0] * compliance) / lever_m, np.log(k0), 1.5]
    fit = least_squares(residual, x0, bounds=([-np.inf, -50.0, 1.0], [np.inf, 50.0, MAX_CONTACT_EXPONENT]))
    if not fit.success:
        return None
    return float(np.exp(fit.x[1])), float(fit.x[2])


def law_through_secant(secant_stiffness_n_per_m, exponent, window_n=(1.0, 3.0)):
    """The c of F = c delta^n whose secant between the window's forces is the measured k_o:
    delta(F_hi) - delta(F_lo) = (F_hi - F_lo) / k_o with delta = (F / c)^(1/n). The fit's c is
    poorly pinned where the arm's own compliance dominates (a stiff object) and n trades off
    against the first touch; the secant is what the probe measures best."""
    lo, hi = window_n
    n = float(exponent)
    return ((hi ** (1.0 / n) - lo ** (1.0 / n)) * secant_stiffness_n_per_m / (hi - lo)) ** n


def indentation_m(force_n, coefficient, exponent):
    """delta = (F / c)^(1/n): the indentation of the contact law at force F."""
    return (max(force_n, 0.0) / coefficient) ** (1.0 / exponent)


def torque_sigma_nm(full_scale_nm, noise_fraction, quantization_bits):
    """The standard deviation of one torque reading: the sensor's white noise (a fraction of full
    scale) and its quantisation step q = 2 FS / 2^bits, uniform within +/- q/2 (q^2 / 12), added
    in quadrature."""
    q = 2.0 * full_scale_nm / 2**quantization_bits if quantization_bits > 0 else 0.0
    return float(np.hypot(noise_fraction * full_scale_nm, q / np.sqrt(12.0)))


def compliance_relative_sigma(delta_tau_nm, torque_sigma, samples_per_level):
    """The relative standard error of the measured compliance 1/k_i = P_C^2 d_theta / d_tau.

    Each level's angle is read off a line of angle against torque through the N samples within
    its band (`angle_at_torque`): the torque's noise sigma shifts it by s sigma / sqrt(N), s the
    line's slope d_theta / d_tau (the encoder's own error is far smaller). d_theta is the
    difference of two such readings, so sigma(d_theta) / d_theta = sqrt(2) sigma / (d_tau sqrt(N)).
    Hand-worked for the elbow (FS 4.5 Nm: noise 0.00225 Nm, q = 0.0022 Nm, sigma 0.00234 Nm),
    d_tau = 0.24 Nm and 120 samples a band: 0.13 %."""
    n = max(float(samples_per_level), 1.0)
    return float(np.sqrt(2.0) * torque_sigma / (abs(delta_tau_nm) * np.sqrt(n)))


def object_stiffness_or_bound(total_stiffness, arm_stiffness, total_relative_sigma, arm_relative_sigma, max_relative_error: float = 0.05):
    """k_o from eq. (6), or a lower bound where the object's compliance is too small to resolve.

    The object's compliance is what the arm's own leaves of the total: c_o = 1/k_i - 1/k_r. Its
    standard error adds the measurement's (`total_relative_sigma` of 1/k_i) and the arm model's
    (`arm_relative_sigma` of 1/k_r) in quadrature, sigma. An error of k_i or k_r is multiplied by
    about k_o / k_r in k_o (d k_o / k_o = (k_o / k_i) d k_i / k_i - (k_o / k_r) d k_r / k_r), so
    the stiffer the object against the arm, the less it can be told from rigid. Where the
    relative standard error sigma / c_o is at most `max_relative_error`, k_o = 1 / c_o is
    reported; otherwise the lower bound 1 / (c_o + 2 sigma), which the truth exceeds unless the
    errors are more than two standard errors out (one-sided, about 98 % of the time).
    Hand-worked: k_r = 1100 N/m known to 1.5 %, k_i measured to 0.13 %: sigma = 1.37e-5 m/N, so
    objects up to c_o = 2.7e-4 m/N (3650 N/m, 3.3 k_r) are measured.

    Returns (k_o or its lower bound in N/m, whether it is a lower bound)."""
    c_i, c_r = 1.0 / float(total_stiffness), 1.0 / float(arm_stiffness)
    sigma = float(np.hypot(total_relative_sigma * c_i, arm_relative_sigma * c_r))
    c_o = c_i - c_r
    if c_o > 0.0 and sigma <= max_relative_error * c_o:
        return float(object_stiffness_n_per_m(total_stiffness, arm_stiffness)), False
    return 1.0 / (max(c_o, 0.0) + 2.0 * sigma), True
