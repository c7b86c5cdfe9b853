"""The contact_isolation task's scores: each push's figures (the truth's contact against the
observer's flag, its latency and the link it named; the contact point against the truth's centre
of pressure), and the false alarms. The truth (the plant's contact results) is read here, for
scores only."""

import functools
import typing

import numpy as np
from pydrake.multibody.tree import BodyIndex

from tactile_drake.arms import arm_description
from tactile_drake.core.scoring import at_first
from tactile_drake.core.station import Station
from tactile_drake.perception.contact_point_isolation import isolate
from tactile_drake.perception.contact_point_isolator import ISOLATION, point_jacobians_T
from tactile_drake.perception.link_surface import link_surfaces
from tactile_drake.perception.press_stiffness import PRESS
from tactile_drake.perception.press_stiffness_estimator import PRESS_ESTIMATE
from tactile_drake.perception.rigid_arm_dynamics import RigidArmDynamics
from tactile_drake.perception.rigid_momentum_observer import THRESHOLD_SIGMAS
from tactile_drake.world.truth import TRUTH

# A contact counts as detected when the observer flags it within this of the truth's force first
# reaching DETECTION_FORCE_N (a push's force rises over its ramp, and its torques with it: none
# can be seen before it has them), or, for a push that never reaches that force, at any time it
# touches; a flag raised further than this from any true contact is a false alarm. s.
DETECTION_WINDOW_S = 0.05
DETECTION_FORCE_N = 3.0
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
    # the time its force first reached DETECTION_FORCE_N, if it did
    at_force = at_first(t, touching & (truth[:, TRUTH["force_n"]] >= DETECTION_FORCE_N))
    deadline = (at_force if at_force is not None else float(t[np.flatnonzero(touching)[-1]])) + window_s
    named = log["touched_link"][held, 0] if held.any() else np.array([])
    r, true_tau = log["external_torque_nm"][held], log["true_external_torque_nm"][held]
    flag = log["contact"][:, 0] > 0
    true_end = float(t[np.flatnonzero(touching)[-1]])
    after = (t > true_end) & (t <= push.start_s + push.duration_s + 1.0)
    lowered = at_first(t[after], ~flag[after]) if after.any() else None
    figures.update(point_figures(station, log, held))
    if "press_estimate" in log:
        figures.update(press_figures(station, log, inside))
    figures.update(
        contact_end_true_s=true_end,
        flag_after_release_s=None if lowered is None else lowered - true_end,
        link_index_true=int(np.bincount(true_links).argmax()),
        force_n=float(truth[held, TRUTH["force_n"]].mean()) if held.any() else None,
        detected=detected_at is not None and detected_at <= deadline,
        detection_latency_s=None if detected_at is None else detected_at - true_start,
        force_reached_detection_force=at_force is not None,
        detection_after_detection_force_s=None if detected_at is None or at_force is None else detected_at - at_force,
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
    weights = log["contact_threshold_nm"][i, : link + 1] / THRESHOLD_SIGMAS
    found = isolate(points, normals, jacobians_T, log["contact_torque_nm"][i, : link + 1], weights)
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


def true_press_stiffness_n_per_m(station: Station, log: dict, level_1, level_2) -> typing.Optional[float]:
    """The object's stiffness as the plant has it over a press's two levels (sample masks): the
    true force's increment along the true contact normal over the true motion into the object of
    the link's material point at the first level's centre of pressure (its place in the link's
    frame, taken to the second level's pose). None where either level has no contact."""
    truth = log["contact_truth"]
    if not (level_1.any() and level_2.any()) or not (truth[level_1, TRUTH["force_n"]] > 0).all() or not (truth[level_2, TRUTH["force_n"]] > 0).all():
        return None
    plant, instance = station.plant, station.arm.model_instance
    context = plant.CreateDefaultContext()
    nq = plant.num_positions(instance)
    body = plant.get_body(BodyIndex(int(truth[level_1, TRUTH["body_index"]][0])))
    force_1, force_2 = truth[level_1][:, TRUTH["force_W"]].mean(axis=0), truth[level_2][:, TRUTH["force_W"]].mean(axis=0)
    normal = force_1 / np.linalg.norm(force_1)  # along the force on the arm: out of the object
    cop_1 = truth[level_1][:, TRUTH["centre_of_pressure_W"]].mean(axis=0)
    plant.SetPositions(context, instance, log["plant_state"][level_1, :nq].mean(axis=0))
    point_B = body.EvalPoseInWorld(context).inverse().multiply(cop_1)
    plant.SetPositions(context, instance, log["plant_state"][level_2, :nq].mean(axis=0))
    moved = body.EvalPoseInWorld(context).multiply(point_B) - cop_1
    into = -float(normal @ moved)
    return float(normal @ (force_2 - force_1)) / into if into > 0 else None


def press_figures(station: Station, log: dict, inside) -> dict:
    """A press back's figures within a push (`inside`, a sample mask): its estimate (the last
    made there: the object's stiffness from the encoders, seed 000's from the command, whether
    each is a lower bound, k_r at the point) against the truth over the same two levels
    (`true_press_stiffness_n_per_m`). Empty where no press was made."""
    estimate = log["press_estimate"]
    t = log["time_s"]
    made_at = estimate[:, PRESS_ESTIMATE["time_s"]]
    made = np.flatnonzero(inside & (estimate[:, PRESS_ESTIMATE["done"]] > 0) & (made_at >= t[inside][0]) & (made_at <= t[inside][-1]))
    if not len(made):
        return {"pressed": False}
    i = int(made[-1])
    e = estimate[i]
    measuring = log["press"][:, PRESS["measuring"]]
    window = inside & (t <= t[i])
    k_true = true_press_stiffness_n_per_m(station, log, window & (measuring == 1), window & (measuring == 2))
    figures = {"pressed": True, "stiffness_true_n_per_m": k_true}
    for name in ("stiffness_n_per_m", "stiffness_combined_n_per_m", "arm_stiffness_n_per_m", "total_stiffness_n_per_m", "delta_x_m", "delta_force_n"):
        figures[name] = float(e[PRESS_ESTIMATE[name]])
    for name in ("stiffness_lower_bound", "stiffness_combined_lower_bound"):
        figures[name] = bool(e[PRESS_ESTIMATE[name]])
    if k_true:
        figures["stiffness_relative_error"] = figures["stiffness_n_per_m"] / k_true - 1.0
        figures["stiffness_combined_relative_error"] = figures["stiffness_combined_n_per_m"] / k_true - 1.0
    return figures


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
