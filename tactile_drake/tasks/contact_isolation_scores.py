"""The contact_isolation task's scores: each push's figures (the truth's contact against the
observer's flag, its latency and the link it named; the contact point against the truth's centre
of pressure), and the false alarms. The truth (the plant's contact results) is read here, for
scores only."""

import functools

import numpy as np
from pydrake.multibody.tree import BodyIndex

from tactile_drake.arms import arm_description
from tactile_drake.core.scoring import at_first
from tactile_drake.core.station import Station
from tactile_drake.perception.contact_point_isolation import isolate
from tactile_drake.perception.contact_point_isolator import ISOLATION, point_jacobians_T
from tactile_drake.perception.link_surface import link_surfaces
from tactile_drake.perception.rigid_arm_dynamics import RigidArmDynamics
from tactile_drake.perception.rigid_momentum_observer import THRESHOLD_SIGMAS
from tactile_drake.world.truth import TRUTH

# A contact counts as detected when the observer flags it within this of the truth's first
# contact, s; a flag raised further than this from any true contact is a false alarm.
DETECTION_WINDOW_S = 0.05
# The link surfaces' point spacing the isolator searches, m.
SURFACE_SPACING_M = 0.01


def link_index(station: Station, body_index) -> int:
    """The index (base to tip) of the joint that moves the arm body `body_index`, the bodies
    welded to a link counting as that link; -1 for none."""
    plant, instance = station.plant, station.arm.model_instance
    joints = [plant.GetJointByName(name, instance) for name in station.arm.description.joint_names]
    children = {joint.child_body().index(): k for k, joint in enumerate(joints)}
    body = plant.get_body(BodyIndex(int(body_index)))
    while body.index() not in children:
        parent = [plant.get_joint(j) for j in plant.GetJointIndices(instance) if plant.get_joint(j).child_body().index() == body.index()]
        if not parent:
            return -1
        body = parent[0].parent_body()
    return children[body.index()]


def push_figures(station: Station, log: dict, push, window_s: float = DETECTION_WINDOW_S) -> dict:
    """One push's figures: the truth's contact (its start, the link, the force held) against the
    observer's flag, its latency and the link it named (over the push's held part)."""
    t = log["time_s"]
    truth = log["contact_truth"]
    inside = (t >= push.start_s) & (t <= push.start_s + push.duration_s)
    touching = inside & (truth[:, TRUTH["force_n"]] > 0)
    true_start = at_first(t, touching)
    figures = {"link": push.link, "start_s": push.start_s, "contact_true": bool(touching.any()), "contact_time_true_s": true_start}
    if not touching.any():
        return figures
    held = touching & (t >= push.start_s + push.ramp_s + 0.2) & (t <= push.start_s + push.duration_s - push.ramp_s)
    true_links = [link_index(station, int(b)) for b in truth[touching, TRUTH["body_index"]]]
    flagged = inside & (t >= true_start - window_s) & (log["contact"][:, 0] > 0)
    detected_at = at_first(t, flagged)
    named = log["touched_link"][held, 0] if held.any() else np.array([])
    r, true_tau = log["external_torque_nm"][held], log["true_external_torque_nm"][held]
    flag = log["contact"][:, 0] > 0
    true_end = float(t[np.flatnonzero(touching)[-1]])
    after = (t > true_end) & (t <= push.start_s + push.duration_s + 1.0)
    lowered = at_first(t[after], ~flag[after]) if after.any() else None
    figures.update(point_figures(station, log, held))
    figures.update(
        contact_end_true_s=true_end,
        flag_after_release_s=None if lowered is None else lowered - true_end,
        link_index_true=int(np.bincount(true_links).argmax()),
        force_n=float(truth[held, TRUTH["force_n"]].mean()) if held.any() else None,
        detected=detected_at is not None and detected_at <= true_start + window_s,
        detection_latency_s=None if detected_at is None else detected_at - true_start,
        link_index_named=int(np.bincount(named.astype(int) + 1).argmax() - 1) if len(named) else None,
        external_torque_error_max_nm=float(np.abs(r - true_tau).max()) if held.any() else None,
        external_torque_true_max_nm=float(np.abs(true_tau).max()) if held.any() else None,
    )
    return figures


def point_figures(station: Station, log: dict, held) -> dict:
    """The contact point's figures over a push's held part: the isolator's last estimate there
    against the truth's centre of pressure, whether it was ambiguous and how far its candidate set
    spread; and, searched again at that sample from the logged encoder angles and observer outputs
    (what the isolator read), how near the candidate set comes to the truth."""
    estimates = np.flatnonzero(held & (log["isolation"][:, ISOLATION["link"]] >= 0))
    if not len(estimates):
        return {"point_estimated": False}
    i = int(estimates[-1])
    row = log["isolation"][i]
    truth_W = log["contact_truth"][i, TRUTH["centre_of_pressure_W"]]
    link = int(row[ISOLATION["link"]])
    points, normals, jacobians_T = point_jacobians_T(kinematics_of(station.arm.name), log["joint_angles_rad"][i], link, *surfaces_of(station.arm.name)[link])
    weights = log["threshold_nm"][i, : link + 1] / THRESHOLD_SIGMAS
    found = isolate(points, normals, jacobians_T, log["external_torque_nm"][i, : link + 1], weights)
    return {
        "point_estimated": True,
        "point_estimated_W_m": row[ISOLATION["point_W_m"]].tolist(),
        "point_true_W_m": truth_W.tolist(),
        "point_error_m": float(np.linalg.norm(row[ISOLATION["point_W_m"]] - truth_W)),
        "point_ambiguous": bool(row[ISOLATION["ambiguous"]]),
        "point_candidates_spread_m": float(row[ISOLATION["spread_m"]]),
        "point_candidates": len(found.candidates_W),
        "point_candidate_nearest_truth_m": float(np.min(np.linalg.norm(found.candidates_W - truth_W, axis=1))),
        "force_estimated_W_n": row[ISOLATION["force_W_n"]].tolist(),
        "force_true_W_n": log["contact_truth"][i, TRUTH["force_W"]].tolist(),  # the world's on the arm, as the estimate
    }


@functools.lru_cache(maxsize=4)
def _kinematics_of(description) -> RigidArmDynamics:
    return RigidArmDynamics(description.name)


def kinematics_of(arm_name: str) -> RigidArmDynamics:
    """The arm's model as the scores' second search uses it, built once per arm: its kinematics
    (the point Jacobians), which no mass error changes, are the isolator's."""
    return _kinematics_of(arm_description(arm_name))


@functools.lru_cache(maxsize=4)
def _surfaces_of(description) -> dict:
    return link_surfaces(description.name, SURFACE_SPACING_M)


def surfaces_of(arm_name: str) -> dict:
    """The arm's link surfaces as the isolator searches them (for the scores' second search)."""
    return _surfaces_of(arm_description(arm_name))


def false_alarms(log: dict, window_s: float = DETECTION_WINDOW_S) -> list:
    """The times (s) at which the observer raised its flag with no true contact within `window_s`
    of it. (A flag stays up a little after a contact ends: the residual is a lag of the external
    torque, and decays from the push's torques to half the threshold in a few time constants;
    that is not an alarm.)"""
    t = log["time_s"]
    touching = log["contact_truth"][:, TRUTH["force_n"]] > 0
    flag = log["contact"][:, 0] > 0
    rises = np.flatnonzero(flag[1:] & ~flag[:-1]) + 1
    return [float(t[i]) for i in rises if not touching[(t >= t[i] - window_s) & (t <= t[i] + window_s)].any()]
