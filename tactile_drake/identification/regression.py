"""Identification of the WAM's model (seed 001 section 3.2): the excitation, the least-squares fit
of the base parameters (eqs. 3.7-3.8) and the Coulomb friction from torque ramps. Plain functions
of recorded numbers; `tactile_drake.identification.wam_experiments` runs the experiments that record them.

Where this departs from the seed: the seed puts the ramps' S into the fit as known. A ramp reads
S high by the torque the joint gathers between breaking away and being seen to move (here 5-6 %),
and sign(qd) is correlated with the regressor's columns, so that bias moved the inertial base
parameters by up to 7 %. The fit therefore estimates S beside the ten base parameters (three more
columns, the ramps' values its check); with S known exactly the two agree.

What the seed's Psi can and cannot give: `tactile_drake.control.wam_dynamics` (rank 10, the ten base
parameters).
"""

import dataclasses

import numpy as np
from scipy.signal import savgol_filter

from tactile_drake.control.wam_dynamics import BASE_PARAMETER_NAMES, NUM_INERTIAL, WamGeometry, regressor

# Excitation: per joint, a sum of sines about a centre (rad), frequencies in Hz. The rates reach
# about 1 rad/s and the accelerations 3-6 rad/s^2, so inertia, Coriolis, gravity and viscous
# friction all carry weight in the torques; the elbow stays bent (theta3 < 0) away from the
# stretched arm's singularity.
EXCITATION_CENTRE_RAD = np.array([0.0, 0.2, -1.2])
EXCITATION_AMPLITUDE_RAD = np.array([[0.5, 0.3, 0.15], [0.35, 0.2, 0.1], [0.45, 0.25, 0.1]])
EXCITATION_FREQUENCY_HZ = np.array([[0.13, 0.31, 0.53], [0.17, 0.37, 0.61], [0.11, 0.29, 0.47]])
EXCITATION_PHASE_RAD = np.array([[0.0, 1.0, 2.0], [0.5, 2.5, 1.5], [1.2, 0.3, 2.2]])

# Rows where a joint turns slower than this are left out of the fit: near a reversal the
# joint sticks, and its friction is not S sign(qd) until the bristles have crossed their
# presliding give (2 S/k, up to 0.4 mrad: at 1.5 rad/s^2 about 0.1 rad/s).
MIN_FIT_RATE_RAD_PER_S = 0.1


def excitation_rad(time_s: float):
    """The excitation's (q, qd, qdd) of the three controlled joints at `time_s`."""
    w = 2.0 * np.pi * EXCITATION_FREQUENCY_HZ
    arg = w * time_s + EXCITATION_PHASE_RAD
    q = EXCITATION_CENTRE_RAD + (EXCITATION_AMPLITUDE_RAD * np.sin(arg)).sum(axis=1)
    qd = (EXCITATION_AMPLITUDE_RAD * w * np.cos(arg)).sum(axis=1)
    qdd = -(EXCITATION_AMPLITUDE_RAD * w**2 * np.sin(arg)).sum(axis=1)
    return q, qd, qdd


@dataclasses.dataclass(frozen=True)
class MeasurementNoise:
    """What the identification's recordings carry (the noisy case).

    torque_nm: white noise on each joint torque (the WAM's motor currents times their torque
        constants; about 1 % of the shoulder's working torque).
    angle_rad: white noise on each encoder reading, beside its quantisation (a count,
        `wam_station.ENCODER_RESOLUTION_RAD`).
    """

    torque_nm: float = 0.05
    angle_rad: float = 2e-5


def differentiate(time_s, angles_rad, window_s: float = 0.051, order: int = 3):
    """(q, qd, qdd) from angles sampled at a constant period, by a Savitzky-Golay fit over
    `window_s`: the rates and accelerations of noisy encoder readings."""
    h = float(time_s[1] - time_s[0])
    n = int(round(window_s / h)) | 1
    return (
        savgol_filter(angles_rad, n, order, axis=0),
        savgol_filter(angles_rad, n, order, deriv=1, delta=h, axis=0),
        savgol_filter(angles_rad, n, order, deriv=2, delta=h, axis=0),
    )


def stacked_regression(q, qd, qdd, torque_nm, coulomb_nm=None, geometry: WamGeometry = WamGeometry(), min_rate_rad_per_s: float = MIN_FIT_RATE_RAD_PER_S, viscous_rates=None):
    """Eq. 3.8: Lambda and Pi, one row per joint and sample. The weighed forearm's part moves to
    the torque's side, and so does the Coulomb friction where `coulomb_nm` is given (the seed's
    way, S from the ramps first); with None, three columns sign(qd_i) are appended and the fit
    gives S beside the ten base parameters. Rows of joints slower than `min_rate_rad_per_s` are
    left out. `viscous_rates` (default qd) are the rates the viscous friction acts on: a discrete
    plant's implicit damping acts on the step's end velocity."""
    rows, values = [], []
    for k in range(len(q)):
        lam, known = regressor(q[k], qd[k], qdd[k], geometry)
        if viscous_rates is not None:
            lam[:, NUM_INERTIAL:] = np.diag(viscous_rates[k])
        if coulomb_nm is None:
            lam = np.hstack([lam, np.diag(np.sign(qd[k]))])
            pi = torque_nm[k] - known
        else:
            pi = torque_nm[k] - known - np.asarray(coulomb_nm) * np.sign(qd[k])
        keep = np.abs(qd[k]) >= min_rate_rad_per_s
        rows.append(lam[keep])
        values.append(pi[keep])
    return np.vstack(rows), np.concatenate(values)


def least_squares(Lambda, Pi) -> np.ndarray:
    """Psi = (Lambda' Lambda)^-1 Lambda' Pi (the seed's pseudo-inverse), by an orthogonal
    factorisation. ValueError if Lambda is rank deficient (a poor excitation)."""
    rank = np.linalg.matrix_rank(Lambda)
    if rank < Lambda.shape[1]:
        raise ValueError(f"the regressor has rank {rank} < {Lambda.shape[1]}: the excitation is not rich enough")
    return np.linalg.lstsq(Lambda, Pi, rcond=None)[0]


def relative_errors(estimate, truth) -> dict:
    """name -> |estimate - truth| / |truth| for each base parameter."""
    return {name: float(abs(e - t) / abs(t)) for name, e, t in zip(BASE_PARAMETER_NAMES, estimate, truth)}


def coulomb_from_ramps(breakaway_up_nm, breakaway_down_nm) -> np.ndarray:
    """S from the torques at which a ramp up and a ramp down first moved the joint by the
    threshold: the two differ from the joint's static load (gravity, if not compensated exactly)
    by +S and -S, so S = (up - down) / 2 whatever that load is."""
    return 0.5 * (np.asarray(breakaway_up_nm) - np.asarray(breakaway_down_nm))
