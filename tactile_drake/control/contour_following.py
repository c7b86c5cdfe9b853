"""Following an obstacle's outline at constant force (seed 000 section IV), as plain math.

The arm moves toward its target in joint space. Once its link touches an object, the contact's
joint-space normal is g = J_c(d)^T n, with J_c the Jacobian of the contact point (distance d along
the link) and n the direction of the contact force on the arm (away from the object): moving the
joints along +g moves the contact point away from the object at |g|^2 per unit rate, and the
contact force produces the external torque tau_ext = g F. Following the outline is then the
target's motion with its component into the object removed (`tangential_rate`), plus a force loop
along g that holds |F| at its set value (`force_correction_rate`), the desired angles of the joint
impedance being the integral of both.
"""

import numpy as np


def toward_target_rate(desired_rad, target_rad, speed_rad_per_s, slow_down_rad: float = 0.05):
    """A joint-space rate toward the target at `speed`, easing in linearly over the last
    `slow_down_rad` so that the motion stops at the target without overshoot."""
    error = np.asarray(target_rad, dtype=float) - np.asarray(desired_rad, dtype=float)
    distance = np.linalg.norm(error)
    if distance < 1e-12:
        return np.zeros_like(error)
    return speed_rad_per_s * min(1.0, distance / slow_down_rad) * error / distance


def contact_normal_in_joint_space(contact_jacobian, push_direction):
    """g = J_c^T n: the external torque per newton of contact force, and the joint direction
    that moves the contact point away from the object."""
    return np.asarray(contact_jacobian, dtype=float).T @ np.asarray(push_direction, dtype=float)


def tangential_rate(rate, normal, heading=None):
    """`rate` with its component into the object (along -g) removed, and scaled back to its
    speed: the motion along the outline. A rate that leaves the object is kept as it is.

    `heading`, the motion along the outline so far, keeps the direction of travel (as a bug
    algorithm does): where the target lies straight through the object the projection turns
    round, and without a heading the arm would dither about that point for ever. With a heading
    whose own motion along the outline is opposite to the projection's (or the projection
    vanishes), the arm goes on along the heading's direction at the same speed."""
    rate, g = np.asarray(rate, dtype=float), np.asarray(normal, dtype=float)
    into = rate @ g
    if into >= 0.0 or g @ g < 1e-18:
        return rate.copy()
    along = rate - into / (g @ g) * g
    speed = np.linalg.norm(rate)
    if heading is not None:
        heading = np.asarray(heading, dtype=float)
        onward = heading - (heading @ g) / (g @ g) * g
        if np.linalg.norm(onward) > 1e-3 * speed and onward @ along <= 0.0:
            along = onward
    size = np.linalg.norm(along)
    if size < 1e-3 * speed:
        return np.zeros_like(rate)  # the target lies straight through the object: stuck
    return along * speed / size


def along_surface_rate(rate, normal):
    """`rate` less its part along g = J_c^T n, whichever way it points, and scaled back to its
    speed: to first order a motion that neither presses the contact in nor lifts it off
    (g . q_dot = 0), so that the contact rolls along the object while a force loop only trims the
    push (seed 000 III-C, the arm moving along an object). A vanishing g leaves `rate` as it is;
    a rate straight along g gives none."""
    rate, g = np.asarray(rate, dtype=float), np.asarray(normal, dtype=float)
    if g @ g < 1e-18:
        return rate.copy()
    along = rate - (rate @ g) / (g @ g) * g
    size = np.linalg.norm(along)
    if size < 1e-9 * max(np.linalg.norm(rate), 1e-300):
        return np.zeros_like(rate)
    return along * np.linalg.norm(rate) / size


def press_sign(external_torque_nm, side_normal, joint):
    """Which way `joint` turns to press the forearm into the object it has just met, from every
    joint's external torque: +1 or -1.

    A push of F along s n on the forearm (n a normal of its side in the arm's plane, s = +1 or -1
    the side the object is on) gives tau_ext = s F g with g = J_c^T n; `side_normal` is g at the
    middle of the forearm, whose direction in joint space differs little from the true contact's
    (in the plane, g = (d + L_1 cos theta_4, d) for the shoulder and the elbow). So
    s = sign(tau_ext . g), read off the joint that feels most: at first touch near the elbow the
    elbow's own torque is still under its noise while the shoulder's is not. The joint presses
    by moving the contact along -s n: the sign -s sign(g_joint)."""
    g = np.asarray(side_normal, dtype=float)
    side = np.sign(np.asarray(external_torque_nm, dtype=float) @ g)
    return float(-side * np.sign(g[joint])) or 1.0


def on_upper_arm(elbow_torque_integral_nm_s, upper_arm_torque_integral_nm_s, max_ratio):
    """Whether a contact is on the upper arm, from the sizes of the elbow's and of the upper arm's
    joints' external torques integrated over the same time. A force on the upper arm gives the
    elbow nothing; one on the forearm square to it at d from the elbow gives tau_4 / tau_1 =
    d / (d + L_1 cos theta_4) (0.27 at d = 0.1 m, theta_4 = 30 deg; 0.05 only within 15 mm of the
    elbow, where the forearm cannot be slid along anyway). Integrals, not one sample: the elbow's
    own noise, some 0.005 Nm, averages out of them."""
    upper = upper_arm_torque_integral_nm_s
    return upper > 0.0 and elbow_torque_integral_nm_s < max_ratio * upper


def low_pass_direction(previous, new, fraction):
    """One step of a first-order lag on a unit direction: `fraction` (the period over the time
    constant, at most 1) of the way from `previous` toward `new`, normalised again."""
    previous, new = np.asarray(previous, dtype=float), np.asarray(new, dtype=float)
    blended = previous + min(1.0, fraction) * (new - previous)
    size = np.linalg.norm(blended)
    return new.copy() if size < 1e-12 else blended / size


def series_contact_stiffness_n_per_m(object_stiffness_n_per_m, normal, joint_stiffness_nm_per_rad):
    """The stiffness that the force loop pushes against: the object's in series with the joint
    impedance seen at the contact along n, 1/k = 1/k_o + g^T K^-1 g."""
    g = np.asarray(normal, dtype=float)
    arm_compliance = float(np.sum(g**2 / np.asarray(joint_stiffness_nm_per_rad, dtype=float)))
    object_compliance = 0.0 if not np.isfinite(object_stiffness_n_per_m) else 1.0 / object_stiffness_n_per_m
    return 1.0 / (object_compliance + arm_compliance)


def force_correction_rate(force_n, setpoint_n, normal, stiffness_n_per_m, time_constant_s, max_rate_rad_per_s, integral_n_s=0.0):
    """The force loop: a desired-angle rate along g/|g| from the force error e = F - F_set and
    its integral, with gains set against the series stiffness k: moving the desired angles at
    rate r along g/|g| changes the force at -k |g| r, so

        r = (e + integral(e dt) / (4 T)) / (T k |g|),   T = `time_constant_s`,

    gives de/dt = -e/T - integral(e)/(4 T^2) + drift: critically damped, both poles at -1/(2 T).
    The integral takes out a steady drift, such as a tip sliding along a surface whose normal is
    estimated a little off: a proportional loop alone would stand off it by drift T k.
    Clipped to `max_rate`."""
    g = np.asarray(normal, dtype=float)
    size = np.linalg.norm(g)
    if size < 1e-12:
        return np.zeros_like(g)
    error = force_n - setpoint_n + integral_n_s / (4.0 * time_constant_s)
    rate = error / (time_constant_s * stiffness_n_per_m * size)
    return np.clip(rate, -max_rate_rad_per_s, max_rate_rad_per_s) * g / size


def force_from_joint_torque_n(external_torque_nm, normal, joint: int, min_lever_m: float = 0.02):
    """|F| = tau_j / g_j from one joint's torque and its lever g_j (the contact's joint-space
    normal): the elbow's sensor carries a small gravity load, so its non-linearity stays small
    as the arm moves far from where the sensors were tared. None for a lever under `min_lever_m`."""
    lever = float(np.asarray(normal, dtype=float)[joint])
    if abs(lever) < min_lever_m:
        return None
    return max(0.0, float(external_torque_nm[joint]) / lever)


def planar_inverse_kinematics(tip_x_m, tip_z_m, upper_arm_m, forearm_m, elbow_sign: float = 1.0):
    """Shoulder and elbow angles (theta_1, theta_4) that put the tip of a two-link arm hanging
    from the origin at (x, z) in its plane: with theta_2 = theta_3 = 0 the forearm points at
    theta_1 + theta_4 from straight down (seed 000 eqs. 7-8). `elbow_sign` picks the branch
    (+1: elbow bent forward, theta_4 > 0). Raises ValueError out of reach."""
    reach = np.hypot(tip_x_m, tip_z_m)
    cos_elbow = (reach**2 - upper_arm_m**2 - forearm_m**2) / (2.0 * upper_arm_m * forearm_m)
    if not -1.0 <= cos_elbow <= 1.0:
        raise ValueError(f"tip ({tip_x_m:.3f}, {tip_z_m:.3f}) m is out of reach ({reach:.3f} m from the shoulder)")
    theta4 = elbow_sign * np.arccos(cos_elbow)
    # The tip's direction from straight down, less the forearm's share of it.
    direction = np.arctan2(tip_x_m, -tip_z_m)
    theta1 = direction - np.arctan2(forearm_m * np.sin(theta4), upper_arm_m + forearm_m * np.cos(theta4))
    return float(theta1), float(theta4)
