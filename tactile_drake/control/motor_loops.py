"""The loops that the elastic arm's joint-space controllers close, as plain math: the motor
position loop, the safe stop that holds the motors softly once a sensor has failed, and the
force loop that moves a pressing joint's reference (their gains: `MotorLoopGains` of
`arms/description.py`). The press, probe and joint impedance controllers share them."""

import numpy as np


def motor_pd_torque_nm(reference, angle, rate, stiffness, damping, feedforward):
    """The motor position loop: K (ref - theta_m) - D omega_m + feed-forward."""
    return stiffness * (reference - angle) - damping * rate + feedforward


def safe_hold_torque_nm(hold_rad, angles_rad, rates_rad_per_s, stiffness_nm_per_rad, damping_nm_s_per_rad, gravity_torque_nm):
    """The safe stop's motor command once a sensor has failed: the motors held at `hold_rad`
    (where they were when it failed) by a soft position loop of `stiffness_nm_per_rad`, with the
    model gravity torque as feed-forward; no measured torque goes in, and nothing pushes on."""
    return motor_pd_torque_nm(hold_rad, angles_rad, rates_rad_per_s, stiffness_nm_per_rad, damping_nm_s_per_rad, gravity_torque_nm)


def press_reference_rate(resistance_nm, setpoint_nm, direction, gain, max_rate):
    """How fast the pressing joint's reference moves on: toward the object while the object
    resists less than the set torque, back while it resists more, `max_rate` at most."""
    return direction * np.clip(gain * (setpoint_nm - resistance_nm), -max_rate, max_rate)
