"""Joint friction (seed 001 eq. 3.2), for the controller's feed-forward, and the elastoplastic
stick-slip law that the plant applies (joint_stiction.py); and the smoothed Coulomb friction of
the elastic arm's motor drives (motor_drive.py). Plain functions of numbers.

Eq. 3.2 as printed reads, for |qd| <= delta, D = V qd + (S/delta)(sign(qd) qd^2/delta + 2 qd):
at qd = delta that is V delta + 3 S, against V delta + S just outside the band, a jump of 2 S.
A parabola that meets the Coulomb level with zero slope at the band's edge (continuous value and
slope) needs the opposite sign on the square:

    D = V qd + (S/delta) (2 qd - sign(qd) qd^2 / delta)   for |qd| <= delta,
    D = V qd + S sign(qd)                                  otherwise,

which is what `friction_torque_nm` computes (at qd = delta: (S/delta)(2 delta - delta) = S).
"""

import numpy as np

# delta of eq. 3.2. The seed gives none. 0.02 rad/s is above the noise of a velocity measured by
# differencing the encoders at 1 kHz and filtering at 50 Hz (about 0.01 rad/s), so that the
# feed-forward on measured rates does not chatter about zero, and small beside the joint rates of
# the seed's motions (0.1-0.4 rad/s), so that the band is crossed in a few milliseconds.
FRICTION_BAND_RAD_PER_S = 0.02


def friction_torque_nm(qd, viscous_nm_s_per_rad, coulomb_nm, band_rad_per_s: float = FRICTION_BAND_RAD_PER_S) -> np.ndarray:
    """D(qd) of eq. 3.2 (with the parabola's sign corrected: see the module), per joint, N m."""
    qd = np.asarray(qd, dtype=float)
    S, d = np.asarray(coulomb_nm, dtype=float), band_rad_per_s
    inside = (S / d) * (2.0 * qd - np.sign(qd) * qd**2 / d)
    return np.asarray(viscous_nm_s_per_rad) * qd + np.where(np.abs(qd) > d, S * np.sign(qd), inside)


def bristle_step(z_rad, qd_rad_per_s, time_step_s: float, coulomb_nm, bristle_stiffness_nm_per_rad):
    """One step of the elastoplastic stick-slip law: the bristle deflection z follows the joint
    (z += h qd) and slips where its spring would carry more than the Coulomb level, so that
    |bristle_stiffness z| <= S. Returns (the new z, whether each joint slips)."""
    limit = np.asarray(coulomb_nm) / np.asarray(bristle_stiffness_nm_per_rad)
    z = np.asarray(z_rad) + time_step_s * np.asarray(qd_rad_per_s)
    slipping = np.abs(z) >= limit
    return np.clip(z, -limit, limit), slipping


def stick_slip_torque_nm(z_next_rad, slipping, qd_rad_per_s, bristle_stiffness_nm_per_rad, bristle_damping_nm_s_per_rad) -> np.ndarray:
    """The friction torque on the joint (opposing its motion) for the bristle deflection after
    this step: -k z, with the bristle's damping while it sticks. Sliding it is -S sign(qd);
    stuck under an applied torque below S it holds the joint with a deflection of at most S/k
    (a presliding displacement, no creep)."""
    damping = np.where(slipping, 0.0, np.asarray(bristle_damping_nm_s_per_rad) * np.asarray(qd_rad_per_s))
    return -np.asarray(bristle_stiffness_nm_per_rad) * np.asarray(z_next_rad) - damping


def coulomb_friction_nm(velocity_rad_per_s, friction_nm, regularization_rad_per_s):
    """-tau_c tanh(omega / omega_s): Coulomb friction, smoothed so a 1 ms explicit step is stable
    (slope tau_c / omega_s times the step over the rotor inertia stays well below 2)."""
    return -np.asarray(friction_nm) * np.tanh(
        np.asarray(velocity_rad_per_s) / regularization_rad_per_s
    )
