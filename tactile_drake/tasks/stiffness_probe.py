"""The `stiffness_probe` task (seed 000 section III-B, Fig. 3): joints 1 and 4 move at constant
velocity into an object while the contact estimator locates the contact and measures k_o, with
the arm's own stiffness k_r from its model at the contact (1 / k_r = n^T J K^-1 J^T n). After the
estimate the forearm may slide along the object (III-C, method (a)). Its diagram, its summary and
its plots."""

import functools
from pathlib import Path

import numpy as np

from tactile_drake.arms.elastic import ElasticArm
from tactile_drake.arms.tsetserukou import TSETSERUKOU
from tactile_drake.base.plotting import pyplot, save_figure
from tactile_drake.control.probe_controller import FAULT, ProbeController, sinusoid_reference
from tactile_drake.core.scenario import Scenario, SensorSpec, perception_period_s
from tactile_drake.core.scoring import at_first, common_contact_summary, fault_summary, true_class, true_contact_point_at, true_force_n, true_stiffness_at
from tactile_drake.core.station import (
    Station,
    add_fault_monitor,
    add_line_locator,
    any_finished,
    entry_in,
    fault_logs,
    finish,
    measuring_torque_sigma_nm,
    start_elastic_task,
)
from tactile_drake.perception.contact_estimator import ESTIMATE, ContactEstimator, StiffnessProbeParams
from tactile_drake.perception.line_contact_location import POINT, unpack_points
from tactile_drake.tasks import Task
from tactile_drake.tasks.stiffness_probe_spec import ProbeSpec, check_probe_spec
from tactile_drake.world.truth import TRUTH

# The forearm's turn between two lines of the slide. It rolls slowly over the post, and a change
# d_delta of the indentation between two lines moves their meeting by d_delta / turn along them:
# at 1 degree the points are within 0.5-0.8 mm on the stiff posts and 3.7 mm on rubber sponge,
# at the avoidance's 0.5 degree 4-5 mm.
SLIDE_TURN_RAD = np.radians(1.0)


def probe_estimator_params(arm: ElasticArm, scale: float, sensor: SensorSpec) -> StiffnessProbeParams:
    """The estimator's model of the arm's stiffness: the elbow's spring (its motor angle is the
    measurement) and, at the other joints, spring and motor position loop in series; and the
    measuring joint's torque reading's deviation from the scenario's sensors."""
    k_s = arm.params.spring_stiffness_nm_per_rad
    k_p = arm.description.default_gains.motor_stiffness_nm_per_rad
    joint = arm.description.pressing_joint
    joint_stiffness = 1.0 / (1.0 / k_s + 1.0 / k_p)
    joint_stiffness[joint] = k_s[joint]
    return StiffnessProbeParams(
        joint=joint,
        joint_stiffness_nm_per_rad=joint_stiffness,
        arm_stiffness_scale=scale,
        torque_sigma_nm=measuring_torque_sigma_nm(arm, sensor),
    )


def build_stiffness_probe(scenario: Scenario, meshcat=None) -> Station:
    """The `stiffness_probe` task (seed 000 Fig. 3): the arm moves at constant joint velocity into
    an object; the contact estimator locates the contact and measures the object's stiffness.
    The arm's k_r is its model's at the contact, times `probe.arm_stiffness_scale`: nothing is
    calibrated on the scene's objects, which a real arm does not know."""
    start = start_elastic_task(scenario)
    builder, parts, link_start, motor_start = start.builder, start.parts, start.link_start_rad, start.motor_start_rad
    gravity_observer, momentum_observer = start.gravity_observer, start.momentum_observer
    arm, readings, probe = parts.arm, parts.readings, scenario.spec
    period, perception_period = scenario.sensor.period_s, perception_period_s(scenario)
    scale = probe.arm_stiffness_scale
    estimator = builder.AddNamedSystem(
        "contact_estimator", ContactEstimator(parts.model, probe_estimator_params(arm, scale, scenario.sensor), perception_period)
    )
    reference = None
    if probe.motion == "sinusoid":
        reference = functools.partial(
            sinusoid_reference, start_rad=motor_start, amplitude_rad=np.radians(probe.amplitude_deg), period_s=probe.period_s
        )
    controller = builder.AddNamedSystem(
        "probe_controller",
        ProbeController(
            arm,
            start_angles_rad=motor_start,
            velocity_rad_per_s=np.radians(probe.velocity_deg_per_s),
            reference=reference,
            slide_velocity_rad_per_s=np.radians(probe.slide_velocity_deg_per_s) if any(probe.slide_velocity_deg_per_s) else None,
            slide_force_n=probe.slide_force_n,
            hold_torque_nm=parts.model.torque_nm(link_start),
            safety_torque_nm=np.full(arm.num_joints, probe.safety_torque_nm),
            press_joint=arm.description.pressing_joint,
            arm_model=parts.model,
            period_s=period,
        ),
    )
    angles = readings.motor_angles_rad
    builder.Connect(angles, estimator.GetInputPort("motor_angles_rad"))
    builder.Connect(gravity_observer.GetOutputPort("external_torque_nm"), estimator.GetInputPort("external_torque_nm"))
    builder.Connect(gravity_observer.GetOutputPort("link_angles_rad"), estimator.GetInputPort("link_angles_rad"))
    builder.Connect(gravity_observer.GetOutputPort("contact"), estimator.GetInputPort("contact"))
    builder.Connect(angles, controller.GetInputPort("motor_angles_rad"))
    builder.Connect(readings.motor_velocities_rad_per_s, controller.GetInputPort("motor_velocities_rad_per_s"))
    for port in ("external_torque_nm", "model_gravity_torque_nm"):
        builder.Connect(gravity_observer.GetOutputPort(port), controller.GetInputPort(port))
    builder.Connect(estimator.GetOutputPort("estimate"), controller.GetInputPort("estimate"))
    builder.Connect(estimator.GetOutputPort("contact_distance_m"), controller.GetInputPort("contact_distance_m"))
    builder.Connect(gravity_observer.GetOutputPort("link_angles_rad"), controller.GetInputPort("link_angles_rad"))
    builder.Connect(estimator.GetOutputPort("push_direction"), controller.GetInputPort("push_direction"))
    lines = add_line_locator(
        builder,
        "line_contact_locator",
        parts.model,
        perception_period,
        gravity_observer.GetOutputPort("link_angles_rad"),
        controller.GetOutputPort("sliding"),
        estimator.GetOutputPort("push_direction"),
        SLIDE_TURN_RAD,
        SLIDE_TURN_RAD,  # paired with the line just before: the slide turns a few degrees only
    )
    command = controller.GetOutputPort("motor_torque_command_nm")
    builder.Connect(command, parts.drive.GetInputPort("motor_torque_command_nm"))
    monitor = add_fault_monitor(builder, scenario, parts, command)
    builder.Connect(monitor.GetOutputPort("fault"), controller.GetInputPort("fault"))
    logs = {
        "estimate": estimator.GetOutputPort("estimate"),
        "contact_distance_m": estimator.GetOutputPort("contact_distance_m"),
        "motor_torque_command_nm": controller.GetOutputPort("motor_torque_command_nm"),
        "probe_phase": controller.GetOutputPort("phase"),
        **fault_logs(monitor),
    }
    observers = (gravity_observer, momentum_observer)
    # Over once the estimate is made, unless the forearm then slides along the object.
    # A fault stop ends it too.
    estimated = None if any(probe.slide_velocity_deg_per_s) else entry_in(estimator.GetOutputPort("estimate"), ESTIMATE["done"], (1.0,))
    finished = any_finished(estimated, entry_in(controller.GetOutputPort("phase"), 0, (FAULT,)))
    return finish(builder, scenario, parts, observers, logs, meshcat, {"line_points": lines.GetOutputPort("points")}, finished)


def summarize_stiffness_probe(scenario: Scenario, station: Station, log: dict, status: str, rtf: float) -> dict:
    """The summary of a `stiffness_probe` run: the estimates beside the truth."""
    summary = common_contact_summary(scenario, station, log, status, rtf)
    summary.update(fault_summary(scenario, log))
    if (log["probe_phase"][:, 0] == FAULT).any() and status == "ok":
        summary["status"] = "fault_stop"
    estimate = log["estimate"]
    done = estimate[:, ESTIMATE["done"]] > 0
    summary["estimate_time_s"] = at_first(log["time_s"], done)
    if not done.any():
        return summary
    i = int(np.argmax(done))
    e = estimate[i]
    point = e[ESTIMATE["contact_point_x_m"] : ESTIMATE["contact_point_z_m"] + 1]
    centre_of_pressure = log["contact_truth"][i, TRUTH["centre_of_pressure_W"]]
    true_point = true_contact_point_at(station, log, i)
    k_true = true_stiffness_at(station, log, i)
    k_o = e[ESTIMATE["object_stiffness_n_per_m"]]
    summary.update(line_contact_summary(station, log))
    summary.update(
        stiffness_estimate_n_per_m=k_o,
        stiffness_true_n_per_m=k_true,
        classification="dangerous" if e[ESTIMATE["dangerous"]] else "safe",
        classification_true=true_class(k_true),
        contact_points_estimated_m=[point.tolist()],
        contact_points_true_m=[true_point.tolist()],
        contact_point_error_m=float(np.linalg.norm(point - true_point)),
        contact_centre_of_pressure_m=centre_of_pressure.tolist(),
        stiffness_lower_bound=bool(e[ESTIMATE["stiffness_lower_bound"]]),
        contact_distance_m=e[ESTIMATE["contact_distance_m"]],
        total_stiffness_n_per_m=e[ESTIMATE["total_stiffness_n_per_m"]],
        arm_stiffness_n_per_m=e[ESTIMATE["arm_stiffness_n_per_m"]],
        delta_theta_rad=e[ESTIMATE["delta_theta_rad"]],
        delta_tau_nm=e[ESTIMATE["delta_tau_nm"]],
    )
    return summary


def line_contact_summary(station: Station, log: dict) -> dict:
    """The contact points of successive forearm lines (seed 000 III-C) against the truth at
    their times: where the resultant met the forearm's surface then."""
    packed = log.get("line_points")
    if packed is None or int(packed[0]) == 0:
        return {"contact_points_lines_m": None, "contact_point_lines_error_max_m": None}
    points = unpack_points(packed)
    t = log["time_s"]
    force = true_force_n(log)
    errors = []
    for row in points:
        i = min(int(np.searchsorted(t, row[POINT["time_s"]])), len(t) - 1)
        if force[i] > 0:
            true = true_contact_point_at(station, log, i)
            errors.append(float(np.linalg.norm(row[POINT["position_m"]] - true)))
    return {
        "contact_points_lines_m": points[:, POINT["position_m"]].tolist(),
        "contact_point_lines_error_max_m": max(errors) if errors else None,
        "contact_point_lines_error_rms_m": float(np.sqrt(np.mean(np.square(errors)))) if errors else None,
    }


def plot_stiffness_probe(log: dict, summary: dict, out_dir, station: Station) -> list:
    """One probe: the pressing joint's (the elbow's) external torque against its motor angle
    (Fig. 5), with the estimator's torque levels, and the true contact force over time."""
    t = log["time_s"]
    j = station.arm.description.pressing_joint
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    contact = log["contact_flags"].any(axis=1)
    ax = axes[0]
    angle = np.degrees(log["motor_angles_rad"][:, j])
    ax.plot(angle[contact], np.abs(log["external_torque_nm"][contact, j]), "C1", lw=1)
    if summary.get("contact_distance_m"):
        for f in (1.0, 3.0):
            ax.axhline(f * summary["contact_distance_m"], color="k", ls=":", lw=1)
    ax.set_xlabel("elbow motor angle [deg]")
    ax.set_ylabel("elbow external torque [Nm]")
    k, k_true = summary.get("stiffness_estimate_n_per_m"), summary.get("stiffness_true_n_per_m")
    at_least = "at least " if summary.get("stiffness_lower_bound") else ""
    ax.set_title(f"k_o estimate {at_least}{k:.0f} N/m, truth {k_true:.0f} N/m" if k and k_true else "no estimate")
    ax = axes[1]
    ax.plot(t, true_force_n(log), "C3", label="contact force (truth)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force [N]")
    ax.legend()
    path = save_figure(fig, Path(out_dir) / "stiffness_probe.png", dpi=100)
    return [path]


def plot_stiffness_study(logs: dict, summaries: dict, out_dir, j: int = TSETSERUKOU.pressing_joint) -> Path:
    """Seed 000 Figs. 5 and 4 for a set of probes: torque against angle per material (a-e),
    d tau / dt on aluminium (f), measured against model gravity torque and the error (Fig. 4),
    all at joint `j` (the elbow)."""
    plt = pyplot()
    fig, axes = plt.subplots(2, 4, figsize=(16, 7))
    for ax, (material, log) in zip(axes.flat[:5], logs.items()):
        contact = log["contact_flags"].any(axis=1)
        angle = np.degrees(log["motor_angles_rad"][contact, j])
        ax.plot(angle - angle[0] if len(angle) else angle, np.abs(log["external_torque_nm"][contact, j]), "C1")
        s = summaries[material]
        k_o = s["stiffness_estimate_n_per_m"]
        k_o_text = "none" if k_o is None else (f"at least {k_o:.0f}" if s.get("stiffness_lower_bound") else f"{k_o:.0f}")
        ax.set_title(f"{material}: k_o {k_o_text} (truth {s['stiffness_true_n_per_m'] or 0:.0f}) N/m", fontsize=9)
        ax.set_xlabel("elbow angle from contact [deg]")
        ax.set_ylabel("torque [Nm]")
    if "aluminium" in logs:
        log = logs["aluminium"]
        ax = axes.flat[5]
        ax.plot(log["time_s"], log["torque_rate_nm_per_s"][:, j], "C0")
        ax.set_title("aluminium: d tau / dt at the elbow (Fig. 5 f)", fontsize=9)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("dtau/dt [Nm/s]")
    log = next(iter(logs.values()))
    free = ~log["contact_flags"].any(axis=1)
    ax = axes.flat[6]
    ax.plot(log["time_s"][free], log["measured_torque_nm"][free, j], label="measured")
    ax.plot(log["time_s"][free], log["model_gravity_torque_nm"][free, j], "--", label="model gravity")
    ax.set_title("elbow: measured and model gravity torque (Fig. 4 a)", fontsize=9)
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=8)
    ax = axes.flat[7]
    ax.plot(log["time_s"][free], log["external_torque_nm"][free, j], "C2")
    ax.set_title("elbow: estimation error in free motion (Fig. 4 b)", fontsize=9)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("torque [Nm]")
    path = save_figure(fig, Path(out_dir) / "stiffness_study.png", dpi=90)
    return path


TASK = Task(
    name="stiffness_probe",
    section="probe",
    spec_type=ProbeSpec,
    check_spec=check_probe_spec,
    build=build_stiffness_probe,
    summarize=summarize_stiffness_probe,
    plot=plot_stiffness_probe,
    arms=("tsetserukou",),
    shipped_scenario="stiffness_probe_wood.yaml",
    monitors_faults=True,
)
