"""The discrete, critically damped joint impedance of seed 000 section IV (eqs. 10-14), as plain
math; the controller system that uses it comes with the contour-following task.

Eq. (10), with the dots the OCR dropped restored:

    J_d dd(dtheta) + D_d d(dtheta) + K_d dtheta = tau_ext,   dtheta = theta_c - theta_d,

so with x = [dtheta, d(dtheta)/dt] (eq. 11): xdot = A x + B tau_ext,
A = [[0, 1], [-K/J, -D/J]], B = [0, 1/J]. Critical damping, D = 2 sqrt(K J), gives the double
eigenvalue lambda_1 = -omega, omega = sqrt(K/J) (the "fastest non-oscillatory response"). Since
(A - lambda_1 I)^2 = 0 (Cayley-Hamilton), exp(A T) = exp(lambda_1 T) (I + (A - lambda_1 I) T):

    A_d = exp(-omega T) [[1 + omega T, T], [-omega^2 T, 1 - omega T]]

which is the seed's eq. (13), [[1 - lambda_1 T, T], [-K T/J, 1 - lambda_1 T - D T/J]], once
lambda_1 = -sqrt(K/J) is put back. The input matrix (eq. 14) is the integral of exp(A s) B:

    B_d = (1/J) [ (1 - exp(-omega T)(1 + omega T)) / omega^2,  T exp(-omega T) ].
"""

import numpy as np


def critical_damping(stiffness, inertia):
    """D = 2 sqrt(K J): the damping that keeps the impedance critically damped."""
    return 2.0 * np.sqrt(stiffness * inertia)


def continuous_impedance(stiffness, damping, inertia):
    """(A, B) of eq. (11)."""
    A = np.array([[0.0, 1.0], [-stiffness / inertia, -damping / inertia]])
    B = np.array([0.0, 1.0 / inertia])
    return A, B


def discrete_critically_damped_impedance(stiffness, inertia, period_s):
    """(A_d, B_d) of eqs. (12)-(14) for D = 2 sqrt(K J), in closed form."""
    if not (stiffness > 0 and inertia > 0 and period_s > 0):
        raise ValueError("stiffness, inertia and period must be positive")
    omega = np.sqrt(stiffness / inertia)
    decay = np.exp(-omega * period_s)
    T = period_s
    A_d = decay * np.array([[1.0 + omega * T, T], [-omega**2 * T, 1.0 - omega * T]])
    B_d = np.array([(1.0 - decay * (1.0 + omega * T)) / omega**2, T * decay]) / inertia
    return A_d, B_d


def impedance_step(state, external_torque, A_d, B_d):
    """Eq. (12): [dtheta, d(dtheta)] at k + 1 from its value at k and tau_ext held over the step,
    in plain floats (a controller steps one joint at a time, where numpy's per-call cost would be
    most of the work): A_d 2 x 2 and B_d 2, as arrays or nested sequences. Returns a tuple."""
    (a00, a01), (a10, a11) = A_d
    b0, b1 = B_d
    deflection, rate = state
    return a00 * deflection + a01 * rate + b0 * external_torque, a10 * deflection + a11 * rate + b1 * external_torque


# Against a dangerous object the arm softens (seed 000 IV: a compliant arm limits the force on
# what it must not strike); against a safe one it keeps the nominal stiffness.
DANGEROUS_STIFFNESS_RATIO = 0.3


def stiffness_for_class(nominal_stiffness_nm_per_rad, dangerous: bool) -> np.ndarray:
    """The joint stiffness to use once the contact's class is known."""
    nominal = np.asarray(nominal_stiffness_nm_per_rad, dtype=float)
    return nominal * (DANGEROUS_STIFFNESS_RATIO if dangerous else 1.0)
