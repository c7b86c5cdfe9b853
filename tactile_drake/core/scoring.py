"""Truth-side helpers that every task's summary uses: the `summary.json` keys, the figures every
task fills the same way, and the ground truth at a logged sample (for scores only: nothing in
perception or control may call these)."""

import dataclasses
import math

import numpy as np
from pydrake.multibody.tree import BodyIndex

from tactile_drake.core.station import Station
from tactile_drake.hardware.sensor_faults import fault_name
from tactile_drake.world.materials import danger_class
from tactile_drake.world.truth import TRUTH, probe_true_stiffness_n_per_m

# Every summary.json has these keys; null where the task has no such figure.
SUMMARY_KEYS = (
    "task",
    "arm",
    "duration_s",
    "real_time_factor",
    "contact_detected",
    "first_contact_time_s",
    "contact_link",
    "stiffness_estimate_n_per_m",
    "stiffness_true_n_per_m",
    "classification",
    "classification_true",
    "contact_points_estimated_m",
    "contact_points_true_m",
    "contour_estimated_m",
    "contour_error_max_m",
    "contour_error_rms_m",
    "target_reached",
    "final_position_error_m",
    "max_contact_force_n",
    "contact_impulse_n_s",
    "mean_contact_force_n",
    "contact_force_setpoint_n",
    "rms_tracking_error_m",
    "status",
    # The fault monitor's: the kind it saw and when, null where it saw none or the
    # task has no monitor.
    "fault_detected",
    "fault_detected_time_s",
)


def at_first(values, mask):
    """The value (a time, a force) at the first sample where `mask` holds; None if it never does."""
    return float(values[np.argmax(mask)]) if mask.any() else None


def json_ready(summary: dict, digits: int = 6) -> dict:
    """Strict JSON: numbers rounded to `digits`, non-finite numbers (a rigid object's infinite
    stiffness) written as null; strings, booleans and None kept."""

    def rounded(x):
        if x is None or isinstance(x, (str, bool)):
            return x
        if isinstance(x, (list, tuple, np.ndarray)):
            return [rounded(v) for v in x]
        if isinstance(x, dict):
            return {str(k): rounded(v) for k, v in x.items()}
        x = float(x)
        return round(x, digits) if math.isfinite(x) else None

    return {k: rounded(v) for k, v in summary.items()}


def fault_summary(scenario, log: dict) -> dict:
    """What the fault monitor saw (its logged, latched outputs): `fault_detected` (the kind, or
    None), `fault_detected_time_s`, `fault_detected_joint`; and the scenario's injected faults,
    echoed for reference (`faults_injected`)."""
    seen = bool(log["fault"][-1, 0]) if len(log["fault"]) else False
    return {
        "fault_detected": fault_name(log["fault_kind"][-1, 0]) if seen else None,
        "fault_detected_time_s": float(log["fault_time_s"][-1, 0]) if seen else None,
        "fault_detected_joint": int(log["fault_joint"][-1, 0]) if seen else None,
        "faults_injected": [dataclasses.asdict(fault) for fault in scenario.faults],
    }


def true_force_n(log: dict) -> np.ndarray:
    """The magnitude of the total contact force on the arm at every sample, N."""
    return log["contact_truth"][:, TRUTH["force_n"]]


def base_summary(scenario, status: str, rtf: float) -> dict:
    """Every key of SUMMARY_KEYS, None but the run's own: task, arm, duration, speed, status."""
    summary = dict.fromkeys(SUMMARY_KEYS)
    summary.update(task=scenario.task, arm=scenario.arm, duration_s=scenario.duration_s, real_time_factor=rtf, status=status)
    return summary


def common_contact_summary(scenario, station: Station, log: dict, status: str, rtf: float) -> dict:
    """The keys every task fills the same way: detection, the touching link, force figures."""
    t = log["time_s"]
    truth = log["contact_truth"]
    force = truth[:, TRUTH["force_n"]]
    in_contact = force > 0
    flagged = log["contact_flags"].any(axis=1)
    flagged_momentum = log["momentum_contact_flags"].any(axis=1)
    summary = base_summary(scenario, status, rtf)
    summary.update(
        contact_detected=bool(flagged.any()),
        first_contact_time_s=at_first(t, flagged),
        first_contact_time_true_s=at_first(t, in_contact),
        first_contact_time_momentum_s=at_first(t, flagged_momentum),
        first_impact_time_s=at_first(t, log["impact"][:, 0] > 0),
        # How hard the arm touched before it knew: the true force when each flag first rose.
        contact_force_at_detection_n=at_first(force, flagged),
        contact_force_at_detection_momentum_n=at_first(force, flagged_momentum),
        status=status,
    )
    if in_contact.any():
        dt = np.diff(t, prepend=t[0])
        body = int(np.bincount(truth[in_contact, TRUTH["body_index"]].astype(int)).argmax())
        summary["contact_link"] = station.plant.get_body(BodyIndex(body)).name()
        summary["max_contact_force_n"] = float(force.max())
        summary["contact_impulse_n_s"] = float(np.sum(force * dt))
        summary["mean_contact_force_n"] = float(force[in_contact].mean())
    return summary


def touched_object(station: Station, point_W):
    """The object whose centre is nearest the contact point (ground truth, for scoring)."""
    if not station.objects:
        return None
    distances = [np.linalg.norm(o.X_WO.translation() - point_W) for o in station.objects]
    return station.objects[int(np.argmin(distances))]


def forearm_pose_W(station: Station, plant_state):
    """X_WF of the forearm at a logged plant state (ground truth, for scoring); its frame's -z
    points from the elbow along the forearm."""
    plant = station.plant
    context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(context, plant_state)
    return plant.EvalBodyPoseInWorld(context, plant.GetBodyByName("forearm", station.arm.model_instance))


def true_surface_contact_point(station: Station, plant_state, centre_of_pressure, force_on_arm):
    """Where the contact's resultant meets the forearm's surface (ground truth, for scoring):
    the centre of pressure moved along the force's line of action to the forearm's radius. For a
    soft contact that wraps around the forearm, the centre of pressure itself lies inside it."""
    X = forearm_pose_W(station, plant_state)
    elbow, axis = X.translation(), -X.rotation().col(2)
    direction = force_on_arm / np.linalg.norm(force_on_arm)
    # The line of action meets the axis (pressure on a cylinder acts through its axis).
    closest = centre_of_pressure - ((centre_of_pressure - elbow) @ direction) * direction
    on_axis = elbow + ((closest - elbow) @ axis) * axis
    return on_axis - station.arm.params.forearm_radius_m * direction


def true_contact_point_at(station: Station, log: dict, index: int):
    """`true_surface_contact_point` at logged sample `index`."""
    truth = log["contact_truth"][index]
    return true_surface_contact_point(
        station, log["plant_state"][index], truth[TRUTH["centre_of_pressure_W"]], truth[TRUTH["force_W"]]
    )


def _on_forearm_tip(station: Station, X_WF, point_W) -> bool:
    """Whether a (true) contact point lies past the end of the forearm's side, on its rounded tip."""
    along = -(X_WF.inverse() @ np.asarray(point_W, dtype=float))[2]  # the forearm points along -z
    return bool(along > station.arm.params.forearm_length_m)


def true_stiffness_at(station: Station, log: dict, index: int, along_force: bool = False):
    """The probe-measured stiffness of the touched object at the true contact of sample `index`
    (ground truth, for scoring), along the surface normal or, with `along_force`, along the true
    contact force; None where the probe cannot bracket the window."""
    truth = log["contact_truth"][index]
    centroid = truth[TRUTH["centre_of_pressure_W"]]
    touched = touched_object(station, centroid)
    if touched is None:
        return None
    X_WF = forearm_pose_W(station, log["plant_state"][index])
    axis = X_WF.rotation().col(2)
    try:
        push = truth[TRUTH["force_W"]] if along_force else None
        tip = _on_forearm_tip(station, X_WF, centroid)
        return probe_true_stiffness_n_per_m(touched, centroid, axis, push, tip=tip)
    except ValueError:
        return None


def true_class(stiffness_n_per_m):
    """The danger class of a true stiffness, None where there is none."""
    return danger_class(stiffness_n_per_m) if stiffness_n_per_m is not None else None
