"""The contour tracker's motion math, per stage, as plain functions of the stage machine's data
(`tactile_drake.control.contour_state`): the probe's settling, the class's stiffness after the
probe, the forearm side's joint-space normal and the elbow's way into the object (back_off), the
upper arm's joints (blocked), and the step along the outline with its force loop and the force
read at the contact's kept place (follow). The stages that use them, and their transitions, are
`tactile_drake.control.contour_stages`."""

from typing import Callable

import numpy as np

from tactile_drake.base.filters import euler_low_pass_gain
from tactile_drake.base.vector3 import cross
from tactile_drake.control.contour_following import (
    contact_normal_in_joint_space,
    force_correction_rate,
    force_from_joint_torque_n,
    low_pass_direction,
    series_contact_stiffness_n_per_m,
    tangential_rate,
    toward_target_rate,
)
from tactile_drake.control.contour_params import ContourTrackerParams
from tactile_drake.control.contour_state import TrackerReading, TrackerState
from tactile_drake.control.joint_impedance import stiffness_for_class
from tactile_drake.perception.contact_estimation import ESTIMATE


def probe_settled(rate_rad_per_s, wanted_rad_per_s, params: ContourTrackerParams) -> bool:
    """Whether the probing joint's rate has settled on the probe's (within
    `probe_settle_fraction` of the probe speed): the probe starts from the back-off's way out at
    the set speed, and while the rate lag turns the elbow round its inertial torques, 0.02 Nm and
    more, are read as external (the gravity observer does not model accelerations). A contact's
    torque levels are the window's forces times the lever, 0.026 Nm at 3 N on a lever of 9 mm: a
    stop read as a contact near the elbow had passed them, and its estimate (4 MN/m) then left
    the force loop too slow to let go of a stiff table (11 N)."""
    j = params.probe_joint
    return bool(abs(float(rate_rad_per_s[j]) - float(wanted_rad_per_s[j])) <= params.probe_settle_fraction * params.probe_speed_rad_per_s)


def class_stiffness_nm_per_rad(params: ContourTrackerParams, estimate, seconds_since_probe: float) -> np.ndarray:
    """The class's stiffness (`stiffness_for_class`), reached from the probe's by a geometric
    blend over `stiffness_blend_s`."""
    target = stiffness_for_class(params.nominal_stiffness_nm_per_rad, bool(estimate[ESTIMATE["dangerous"]]))
    blend = np.clip(seconds_since_probe / params.stiffness_blend_s, 0.0, 1.0) if params.stiffness_blend_s > 0 else 1.0
    return params.probe_stiffness_nm_per_rad ** (1.0 - blend) * target**blend


def side_normal_in_joint_space(elbow_m, tip_m, forearm_jacobian: Callable[[float], np.ndarray]) -> np.ndarray:
    """g = J_c^T n at the middle of the forearm, n its side's normal in the arm's plane (y x axis)."""
    normal = cross([0.0, 1.0, 0.0], tip_m - elbow_m)
    J = forearm_jacobian(0.5 * np.linalg.norm(tip_m - elbow_m))
    return contact_normal_in_joint_space(J, normal / np.linalg.norm(normal))


def upper_arm_joints(params: ContourTrackerParams, num_joints: int) -> np.ndarray:
    """1 for the joints that carry the upper arm: those before the elbow that move."""
    return np.asarray(params.moving_joints, dtype=float) * (np.arange(num_joints) < params.probe_joint)


def elbow_press_rate(state: TrackerState, params: ContourTrackerParams) -> np.ndarray:
    """The elbow's unit rate that presses into the object (`press_sign`)."""
    elbow = np.zeros(len(state.desired_rad))
    elbow[params.probe_joint] = state.press_sign
    return elbow


def along_outline(state: TrackerState, reading: TrackerReading, params: ContourTrackerParams, T: float, stiffness_nm_per_rad, heading=None, kept_place_force=None):
    """One step of following the outline (seed 000 IV; tactile_drake.control.contour_following): the
    target's rate with its part into the object removed, and the force loop's rate along the
    contact's joint-space normal g = J_c^T n while the target lies beyond the object, from |F| read
    off the elbow's torque at the contact distance (the estimator's |F| where its lever is too
    short), against the object's stiffness in series with the joint stiffness
    `stiffness_nm_per_rad`. The state's `distance_m` and `push` keep the contact's place and
    direction where the torques cannot tell them (the torque ratio near square, or |F| read at
    the kept place, `kept_place_force` when the caller has it, too small for the place to stand
    out of the sensors' errors), `force_integral_n_s` the force loop's integral of its error;
    `heading` (or None) is the motion along the outline so far.

    Returns (the rate along the outline, the force loop's rate, |F| in N, those fields' new
    values, and `holding`, as a dict)."""
    p = params
    force = reading.force_n
    distance = reading.contact_distance_m
    push = reading.push_direction
    if p.normal_time_constant_s > 0 and np.linalg.norm(state.push) > 0:
        push = low_pass_direction(state.push, push, euler_low_pass_gain(T, p.normal_time_constant_s))
    known_place = state.distance_m > 0
    if known_place and abs(np.cos(reading.link_rad[p.probe_joint])) < p.min_localization_cos:
        distance = state.distance_m
    if kept_place_force is None:
        kept_place_force = kept_place_force_n(state, reading, p)
    if known_place and kept_place_force < p.release_force_fraction * p.force_setpoint_n:
        distance, push = state.distance_m, state.push
    g = contact_normal_in_joint_space(reading.forearm_jacobian(distance), push) * p.moving_joints
    elbow_force = force_from_joint_torque_n(reading.external_torque_nm, g, p.probe_joint)
    force = force if elbow_force is None else elbow_force
    toward = toward_target_rate(state.desired_rad, p.target_rad, p.speed_rad_per_s)
    correction = np.zeros_like(state.desired_rad)
    integral = state.force_integral_n_s
    if toward @ g <= 0.0:  # the target lies beyond the object: hold the force on it
        k = series_contact_stiffness_n_per_m(reading.estimate[ESTIMATE["object_stiffness_n_per_m"]], g, stiffness_nm_per_rad)
        correction = force_correction_rate(force, p.force_setpoint_n, g, k, p.force_time_constant_s, p.max_correction_rate_rad_per_s, integral)
        if np.linalg.norm(correction) < p.max_correction_rate_rad_per_s:  # no wind-up while clipped
            bound = 4.0 * p.force_time_constant_s * p.force_setpoint_n  # its term at most F_set
            integral = float(np.clip(integral + T * (force - p.force_setpoint_n), -bound, bound))
    else:
        integral = 0.0
    holding = toward @ g <= 0.0
    kept = {"distance_m": float(distance), "push": np.array(push, dtype=float), "force_integral_n_s": integral, "holding": float(holding)}
    return tangential_rate(toward, g, heading), correction, force, kept


def kept_place_force_n(state: TrackerState, reading: TrackerReading, params: ContourTrackerParams) -> float:
    """|F| read off the elbow's torque at the contact's place and direction kept so far (the
    force loop's reading, `force_from_joint_torque_n`), or the estimator's |F| where none is kept
    or the lever is too short. Whether the torques are too small to place the contact anew is
    judged by it, not by the estimator's |F|: that one comes with its own place, and from torques
    a few times their noise the torque ratio puts the place anywhere along the forearm (0.03 to
    0.24 m within 0.2 s, at 0.25 N on a log), and |F| = tau_4 / lever with it, 0.8-1.6 N."""
    if state.distance_m <= 0 or np.linalg.norm(state.push) == 0:
        return reading.force_n
    g = contact_normal_in_joint_space(reading.forearm_jacobian(state.distance_m), state.push) * params.moving_joints
    force = force_from_joint_torque_n(reading.external_torque_nm, g, params.probe_joint)
    return reading.force_n if force is None else force
