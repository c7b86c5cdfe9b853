"""The `tactile_avoidance` task (seed 000 section IV): reach for a target, meet an unknown obstacle,
measure it, soften, follow its outline at constant force, reach the target, and come away with
the obstacle's outline. Its diagram and its summary (the estimates against the truth); how a run
ended is judged in `tactile_avoidance_outcome.py`, its figures drawn in `tactile_avoidance_plots.py`."""

import numpy as np

from tactile_drake.arms.elastic import ElasticArm
from tactile_drake.control.contour_following import planar_inverse_kinematics
from tactile_drake.control.contour_state import BACK_OFF, BLOCKED, FAULT, FOLLOW, LED_AWAY, PROBE, REACHED, STAGE_NAMES
from tactile_drake.control.contour_params import ContourTrackerParams
from tactile_drake.control.contour_tracker import ContourTracker
from tactile_drake.control.joint_impedance_controller import JointImpedanceController
from tactile_drake.core.scenario import Scenario, perception_period_s
from tactile_drake.core.scoring import common_contact_summary, fault_summary, true_class, true_contact_point_at, true_force_n, true_stiffness_at
from tactile_drake.core.station import (
    Station,
    add_fault_monitor,
    add_line_locator,
    entry_in,
    fault_logs,
    finish,
    measuring_torque_sigma_nm,
    start_elastic_task,
)
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.contact_estimator import ESTIMATE, ContactEstimator, StiffnessProbeParams
from tactile_drake.perception.contour import (
    IN_PLANE,
    distance_to_outlines,
    estimate_vertex,
    gathered_points,
    pivot_window_s,
    points_over_vertex,
    reconstruct_contour,
    to_3d,
    touch_times_s,
    touches,
)
from tactile_drake.perception.line_contact_location import PAIR_TURN_RAD, POINT
from tactile_drake.tasks import Task
from tactile_drake.tasks.tactile_avoidance_outcome import avoidance_outcome, avoidance_success, holding_turn_deg
from tactile_drake.tasks.tactile_avoidance_plots import plot_avoidance
from tactile_drake.tasks.tactile_avoidance_spec import AvoidanceSpec, check_avoidance_spec
from tactile_drake.world.outline import true_outlines_xz, true_vertices_xz


def target_angles_rad(arm: ElasticArm, avoidance: AvoidanceSpec) -> np.ndarray:
    """The target as link angles: given, or from the tip position by the planar inverse
    kinematics (joints 2 and 3 at 0)."""
    if avoidance.target_angles_deg:
        return np.radians(avoidance.target_angles_deg)
    x, _, z = avoidance.target_tip_m
    theta1, theta4 = planar_inverse_kinematics(
        x, z, arm.params.upper_arm_length_m, arm.params.forearm_length_m, avoidance.elbow_sign
    )
    return np.array([theta1, 0.0, 0.0, theta4])


def avoidance_estimator_params(arm: ElasticArm, probe_stiffness_nm_per_rad: float, scale: float, sensor) -> StiffnessProbeParams:
    """The estimator's model of the arm's stiffness while it probes: the elbow's spring (its
    motor angle is the measurement) and, at the other joints, spring, motor position loop and the
    stiff probing impedance in series."""
    k_s = arm.params.spring_stiffness_nm_per_rad
    k_p = arm.description.default_gains.motor_stiffness_nm_per_rad
    joint = arm.description.pressing_joint
    joint_stiffness = 1.0 / (1.0 / k_s + 1.0 / k_p + 1.0 / probe_stiffness_nm_per_rad)
    joint_stiffness[joint] = k_s[joint]
    return StiffnessProbeParams(
        joint=joint, joint_stiffness_nm_per_rad=joint_stiffness, arm_stiffness_scale=scale, torque_sigma_nm=measuring_torque_sigma_nm(arm, sensor)
    )


def build_tactile_avoidance(scenario: Scenario, meshcat=None) -> Station:
    """The `tactile_avoidance` task: observers, contact estimator, contour tracker, joint
    impedance, the fault monitor (whose flag stops the tracker and the impedance safely) and
    the gatherer of contact points, on the elastic arm.

    Args:
        scenario: a validated scenario with task `tactile_avoidance`.
        meshcat: a pydrake Meshcat to draw to, or None.
    """
    start = start_elastic_task(scenario)
    builder, parts, link_start = start.builder, start.parts, start.link_start_rad
    gravity_observer, momentum_observer = start.gravity_observer, start.momentum_observer
    arm, readings, avoidance = parts.arm, parts.readings, scenario.spec
    period, perception_period = scenario.sensor.period_s, perception_period_s(scenario)
    target = target_angles_rad(arm, avoidance)
    tracker_params = ContourTrackerParams(
        target_rad=target,
        moving_joints=(np.abs(target - link_start) > 1e-9).astype(float),
        speed_rad_per_s=np.radians(avoidance.speed_deg_per_s),
        approach_speed_rad_per_s=np.radians(avoidance.approach_speed_deg_per_s),
        force_setpoint_n=avoidance.force_setpoint_n,
        nominal_stiffness_nm_per_rad=np.asarray(avoidance.stiffness_nm_per_rad, dtype=float),
        probe_speed_rad_per_s=np.radians(avoidance.probe_speed_deg_per_s),
        probe_joint=arm.description.pressing_joint,
        fault_stiffness_ratio=arm.description.default_gains.safe_stop_stiffness_ratio,
    )
    estimator = builder.AddNamedSystem(
        "contact_estimator",
        ContactEstimator(
            parts.model,
            avoidance_estimator_params(arm, tracker_params.probe_stiffness_nm_per_rad, avoidance.arm_stiffness_scale, scenario.sensor),
            perception_period,
        ),
    )
    tracker = builder.AddNamedSystem("contour_tracker", ContourTracker(parts.model, link_start, tracker_params, period))
    impedance = builder.AddNamedSystem(
        "joint_impedance_controller",
        JointImpedanceController(arm, avoidance.inertia_kg_m2, parts.model.torque_nm(link_start), period_s=period),
    )

    external = gravity_observer.GetOutputPort("external_torque_nm")
    link_angles = gravity_observer.GetOutputPort("link_angles_rad")
    builder.Connect(readings.motor_angles_rad, estimator.GetInputPort("motor_angles_rad"))
    builder.Connect(gravity_observer.GetOutputPort("contact"), estimator.GetInputPort("contact"))
    for system in (estimator, tracker):
        builder.Connect(external, system.GetInputPort("external_torque_nm"))
        builder.Connect(link_angles, system.GetInputPort("link_angles_rad"))
    # The arm moves at several degrees per second: the momentum observer's flag does not mistake
    # its accelerations for contact, where the gravity observer's does (`tactile-drake bench`). Its
    # torque estimate lags by 1/K = 40 ms, which the force loop and the impedance cannot take.
    builder.Connect(momentum_observer.GetOutputPort("contact"), tracker.GetInputPort("contact"))
    builder.Connect(tracker.GetOutputPort("measure"), estimator.GetInputPort("measure"))
    for name in ("estimate", "contact_distance_m", "push_direction", "contact_force_n"):
        builder.Connect(estimator.GetOutputPort(name), tracker.GetInputPort(name))
    builder.Connect(tracker.GetOutputPort("desired_angles_rad"), impedance.GetInputPort("desired_angles_rad"))
    builder.Connect(tracker.GetOutputPort("stiffness_nm_per_rad"), impedance.GetInputPort("stiffness_nm_per_rad"))
    for name in ("external_torque_nm", "model_gravity_torque_nm"):
        builder.Connect(gravity_observer.GetOutputPort(name), impedance.GetInputPort(name))
    builder.Connect(readings.motor_angles_rad, impedance.GetInputPort("motor_angles_rad"))
    builder.Connect(readings.motor_velocities_rad_per_s, impedance.GetInputPort("motor_velocities_rad_per_s"))
    command = impedance.GetOutputPort("motor_torque_command_nm")
    builder.Connect(command, parts.drive.GetInputPort("motor_torque_command_nm"))
    monitor = add_fault_monitor(builder, scenario, parts, command)
    for system in (tracker, impedance):
        builder.Connect(monitor.GetOutputPort("fault"), system.GetInputPort("fault"))
    lines = add_line_locator(
        builder, "contact_point_gatherer", parts.model, perception_period, link_angles, tracker.GetOutputPort("following"), estimator.GetOutputPort("push_direction")
    )
    builder.Connect(tracker.GetOutputPort("indentation_m"), lines.GetInputPort("indentation_m"))
    builder.Connect(tracker.GetOutputPort("contact_distance_m"), lines.GetInputPort("contact_distance_m"))
    builder.Connect(estimator.GetOutputPort("contact_force_n"), lines.GetInputPort("contact_force_n"))

    logs = {
        "estimate": estimator.GetOutputPort("estimate"),
        "contact_distance_m": estimator.GetOutputPort("contact_distance_m"),
        "contact_force_estimate_n": tracker.GetOutputPort("contact_force_n"),
        "stage": tracker.GetOutputPort("stage"),
        "holding": tracker.GetOutputPort("holding"),
        "desired_angles_rad": tracker.GetOutputPort("desired_angles_rad"),
        "stiffness_nm_per_rad": tracker.GetOutputPort("stiffness_nm_per_rad"),
        "compliant_angles_rad": impedance.GetOutputPort("compliant_angles_rad"),
        **fault_logs(monitor),
    }
    observers = (gravity_observer, momentum_observer)
    final_ports = {"line_points": lines.GetOutputPort("points"), "touch_lines": lines.GetOutputPort("touch_lines")}
    finished = entry_in(tracker.GetOutputPort("finished"), 0, (1.0,))
    station = finish(builder, scenario, parts, observers, logs, meshcat, final_ports, finished)
    station.target_link_angles_rad = target
    return station


def summarize_tactile_avoidance(scenario: Scenario, station: Station, log: dict, status: str, rtf: float) -> dict:
    """The summary keys (scoring.SUMMARY_KEYS) of an avoidance run, and the figures behind them; the contour's control
    points and its linear, arc and B-spline curves (for the plot) too."""
    summary = common_contact_summary(scenario, station, log, status, rtf)
    t = log["time_s"]
    stage = log["stage"][:, 0].astype(int)
    force = true_force_n(log)
    summary.update(fault_summary(scenario, log))
    estimate = log["estimate"][-1]
    if estimate[ESTIMATE["done"]]:
        done = int(np.argmax(log["estimate"][:, ESTIMATE["done"]] > 0))
        touching = np.flatnonzero(force[: done + 1] > 0)
        k_true = true_stiffness_at(station, log, int(touching[-1]), along_force=True) if len(touching) else None
        k_o = float(estimate[ESTIMATE["object_stiffness_n_per_m"]])
        summary.update(
            stiffness_estimate_n_per_m=k_o,
            stiffness_lower_bound=bool(estimate[ESTIMATE["stiffness_lower_bound"]]),
            arm_stiffness_n_per_m=float(estimate[ESTIMATE["arm_stiffness_n_per_m"]]),
            stiffness_true_n_per_m=k_true,
            classification="dangerous" if estimate[ESTIMATE["dangerous"]] else "safe",
            classification_true=true_class(k_true),
            stiffness_estimate_time_s=float(t[done]),
        )

    # Contact points from successive forearm lines, and the truth at their times.
    points = gathered_points(log)
    true_points = []
    for time_s in points[:, POINT["time_s"]]:
        i = min(int(np.searchsorted(t, time_s)), len(t) - 1)
        if force[i] > 0:
            true_points.append(true_contact_point_at(station, log, i).tolist())
    summary["contact_points_estimated_m"] = points[:, POINT["position_m"]].tolist()
    summary["contact_points_true_m"] = true_points

    # The vertex, if the forearm pivoted over one (from what the arm measured, on any object), and
    # the contour of the traced outline, the points of such a pivot being that vertex.
    params = station.arm.params
    vertex, cluster, method, touch_lines = estimate_vertex(points[:, IN_PLANE], touches(log), estimate, params.forearm_radius_m, params.forearm_length_m) if len(points) else (None, None, None, [])
    pivot_s = pivot_window_s(points, method, touch_lines, touch_times_s(log))
    traced = points_over_vertex(points, vertex, pivot_s) if pivot_s else points
    summary["contour_pivot_time_s"] = list(pivot_s) if pivot_s else None
    summary["contour_pivot_point_m"] = to_3d([vertex])[0] if pivot_s else None
    outlines = true_outlines_xz(station.objects)
    contour = reconstruct_contour(traced[:, IN_PLANE]) if len(traced) else {}
    if contour:
        # The B-spline is the estimate; the control points and the other two curves are for the plot.
        summary.update(
            contour_estimated_m=to_3d(contour["bspline"]),
            contour_control_points_m=to_3d(contour["control"]),
            contour_linear_m=to_3d(contour["linear"]),
            contour_arc_m=to_3d(contour["arc"]),
        )
    if contour and outlines:
        errors = distance_to_outlines(contour["bspline"], outlines)
        summary.update(
            contour_error_max_m=float(errors.max()),
            contour_error_rms_m=float(np.sqrt(np.mean(errors**2))),
            contour_points_error_rms_m=float(np.sqrt(np.mean(distance_to_outlines(points[:, IN_PLANE], outlines) ** 2))),
            contour_traced_span_m=float(np.linalg.norm(contour["control"][-1] - contour["control"][0])),
        )
    if len(points) and outlines:
        # What the arm found, unreplaced: the raw points' largest distance to the surface, and
        # the B-spline through them (the same as the contour's where no pivot was taken).
        summary["contact_points_error_max_m"] = float(distance_to_outlines(points[:, IN_PLANE], outlines).max())
        raw = reconstruct_contour(points[:, IN_PLANE]) if pivot_s else contour
        summary["contour_raw_error_max_m"] = float(distance_to_outlines(raw["bspline"], outlines).max()) if raw else None
    boxes = [obj for obj in station.objects if obj.spec.shape == "box"]  # a table top has no vertex in reach
    if boxes and len(points):
        corners = np.vstack([true_vertices_xz(obj) for obj in boxes])
        summary["vertex_estimated_m"] = None if vertex is None else to_3d([vertex])[0]
        summary["vertex_cluster_m"] = None if cluster is None else to_3d([cluster])[0]
        summary["vertex_method"] = method
        summary["touch_lines_m"] = [[to_3d([p])[0], to_3d([u])[0]] for p, u in touch_lines]
        if vertex is not None:
            nearest = corners[int(np.argmin(np.linalg.norm(corners - vertex, axis=1)))]
            summary["vertex_true_m"] = to_3d([nearest])[0]
            summary["vertex_error_m"] = float(np.linalg.norm(nearest - vertex))

    # The target, and how near the tip came to it (truth: the plant's link angles).
    model = ArmModel(station.arm.name)
    target = target_angles_rad(station.arm, scenario.spec)
    target_tip = model.forearm_line_m(target)[1]
    final_tip = model.forearm_line_m(log["plant_state"][-1][station.arm.link_q])[1]
    error = float(np.linalg.norm(final_tip - target_tip))
    following = (stage == FOLLOW) & (force > 0)
    holding = following & (log["holding"][:, 0] > 0)
    summary["holding_turn_deg"] = holding_turn_deg(model, log["plant_state"][:, station.arm.link_q], holding)
    reached = bool(error <= scenario.spec.target_tolerance_m)
    noticed = bool(np.isin(stage, (BACK_OFF, PROBE, FOLLOW, BLOCKED, FAULT, LED_AWAY)).any())
    outcome, blocked_by = avoidance_outcome(stage, summary["fault_detected"] is not None, reached, noticed)
    if outcome == "reached" and not len(points) and summary["holding_turn_deg"] < np.degrees(PAIR_TURN_RAD):
        outcome = "brushed_past"
    if status == "ok" and outcome in ("fault_stop", "blocked"):
        summary["status"] = outcome
    summary.update(
        avoidance_outcome=outcome,
        target_reached=reached,
        target_blocked_by=blocked_by,
        final_position_error_m=error,
        target_tip_m=target_tip.tolist(),
        contact_force_setpoint_n=scenario.spec.force_setpoint_n,
        mean_contact_force_n=float(force[following].mean()) if following.any() else None,
        # While the force loop holds it (the let-go, as the target's way leaves the object, apart).
        mean_holding_force_n=float(force[holding].mean()) if holding.any() else None,
        final_contact_force_n=float(force[-1]),
        following_time_s=float(following.sum() * (t[1] - t[0])) if len(t) > 1 else 0.0,
        stages_reached=[STAGE_NAMES[s] for s in sorted(set(stage.tolist()))],
        reached_time_s=float(t[np.argmax(stage == REACHED)]) if (stage == REACHED).any() else None,
    )
    summary["avoidance_success"] = avoidance_success(summary)
    return summary


TASK = Task(
    name="tactile_avoidance",
    section="avoidance",
    spec_type=AvoidanceSpec,
    check_spec=check_avoidance_spec,
    build=build_tactile_avoidance,
    summarize=summarize_tactile_avoidance,
    plot=plot_avoidance,
    arms=("tsetserukou",),
    shipped_scenario="avoid_cylinder.yaml",
    monitors_faults=True,
)
