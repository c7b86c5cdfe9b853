"""Small pieces shared by the contact observers: link angles behind the springs, the sensors'
tare, hysteresis flags, the free-motion baseline and a first-order filter."""

import numpy as np


def link_angles_from_spring(motor_angles_rad, measured_torque_nm, stiffness_nm_per_rad):
    """theta_l = theta_m - tau / k_s: the link angle behind the spring member."""
    return np.asarray(motor_angles_rad) - np.asarray(measured_torque_nm) / stiffness_nm_per_rad


def hysteresis_flags(flags, magnitude, on_threshold, off_threshold):
    """A flag rises when |value| exceeds `on_threshold` and falls only below `off_threshold`."""
    magnitude = np.abs(magnitude)
    flags = np.asarray(flags, dtype=bool)
    return np.where(flags, magnitude > off_threshold, magnitude > on_threshold)


def lowpass_gain(period_s, time_constant_s):
    """The gain a of y += a (u - y): the exact discretisation of a first-order lag."""
    if time_constant_s <= 0:
        return 1.0
    return 1.0 - np.exp(-period_s / time_constant_s)


# Samples averaged for the tare: the first 50 ms, while the arm still rests (its motion starts
# with a smooth ramp); one sample alone would leave its noise and quantisation as an offset.
TARE_SAMPLES = 50


def update_tare(tare, count, offset):
    """The running mean of the sensors' offset from the model over the first TARE_SAMPLES.
    Returns (tare, count)."""
    if count >= TARE_SAMPLES:
        return tare, count
    count += 1
    return tare + (np.asarray(offset) - tare) / count, count


def free_motion_baseline(baseline, residual, flags, gain):
    """The slow offset of an external-torque estimate in free motion, per joint: a first-order
    lag (`gain`, see lowpass_gain) of the residual while its flag is down, held while it is up.

    A torque sensor's non-linearity is a fixed function of its load (2.5 % of full scale at most,
    `sensor_model.nonlinearity_nm`), so as the arm moves its gravity load, and with it the
    reading's deviation, change: the residual tared at the start drifts. Measured on the
    shoulder over a 28-degree reach, 0.025 Nm against a 0.04 Nm threshold, enough with the noise
    to raise a flag where nothing touches. The drift follows the pose, slowly: the deviation's
    slope is at most a few per cent of the load's change (4 % at a third of full scale), and the
    shoulder's gravity torque changes by at most m g l omega = 1.3 Nm/s at 12 deg/s, so at most
    0.05 Nm/s, which a lag of 0.5 s follows within 0.025 Nm. A contact rises far faster: the
    softest object (250 N/m) met at the approach's 3 cm/s pushes the shoulder's torque up at about
    2 Nm/s. The flag is taken on the residual less this baseline."""
    baseline = np.asarray(baseline, dtype=float)
    flags = np.asarray(flags, dtype=bool)
    return np.where(flags, baseline, baseline + gain * (np.asarray(residual, dtype=float) - baseline))
