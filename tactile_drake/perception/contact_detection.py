"""Small pieces shared by the contact observers: link angles behind the springs, the sensors'
tare, hysteresis flags and a first-order filter."""

import math

import numpy as np


def link_angles_from_spring(motor_angles_rad, measured_torque_nm, stiffness_nm_per_rad):
    """theta_l = theta_m - tau / k_s: the link angle behind the spring member."""
    return np.asarray(motor_angles_rad) - np.asarray(measured_torque_nm) / stiffness_nm_per_rad


def hysteresis_flags(flags, magnitude, on_threshold, off_threshold):
    """A flag rises when |value| exceeds `on_threshold` and falls only below `off_threshold`."""
    magnitude = np.abs(magnitude)
    flags = np.asarray(flags, dtype=bool)
    return np.where(flags, magnitude > off_threshold, magnitude > on_threshold)


# The tare averages the samples of the first 50 ms, while the arm still rests (its motion starts
# with a smooth ramp); one sample alone would leave its noise and quantisation as an offset.
TARE_S = 0.05


def tare_samples(period_s: float) -> int:
    """How many samples at `period_s` the tare averages: those of the first TARE_S (50 at 1 kHz,
    13 at 250 Hz)."""
    return max(1, math.ceil(TARE_S / period_s - 1e-9))


def update_tare(tare, count, offset, samples: int):
    """The running mean of the sensors' offset from the model over the first `samples`.
    Returns (tare, count)."""
    if count >= samples:
        return tare, count
    count += 1
    return tare + (np.asarray(offset) - tare) / count, count
