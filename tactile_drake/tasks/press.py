"""The `press` task: the forearm moves into an object and holds a set force (the smallest demo of
the torque sensors and the gravity observer). Its diagram, its summary and its plot."""

from pathlib import Path

import numpy as np

from tactile_drake.base.plotting import pyplot, save_figure
from tactile_drake.control.press_controller import FAULT, PRESS, PressController
from tactile_drake.core.scenario import Scenario
from tactile_drake.core.scoring import at_first, common_contact_summary, fault_summary, true_class, true_force_n, true_stiffness_at
from tactile_drake.core.station import (
    Station,
    add_fault_monitor,
    entry_in,
    fault_logs,
    finish,
    start_elastic_task,
)
from tactile_drake.tasks import Task
from tactile_drake.tasks.press_spec import PressSpec, check_press_spec
from tactile_drake.world.truth import TRUTH


def press_controller(scenario: Scenario, parts, link_start_rad, motor_start_rad) -> PressController:
    """The press section's controller for the arm `parts` (core.station.ArmParts) resting at
    `link_start_rad`, its motors at `motor_start_rad`."""
    arm, press = parts.arm, scenario.spec
    return PressController(
        arm,
        start_angles_rad=motor_start_rad,
        approach_velocity_rad_per_s=np.radians(press.approach_velocity_deg_per_s),
        press_joint=arm.description.pressing_joint,
        force_setpoint_n=press.force_setpoint_n,
        contact_lever_m=press.contact_lever_m,
        contact_threshold_nm=press.contact_threshold_nm,
        hold_torque_nm=parts.model.torque_nm(link_start_rad),
        period_s=scenario.sensor.period_s,
    )


def build_press(scenario: Scenario, meshcat=None) -> Station:
    """The `press` task: the forearm moves into an object and holds a set force; the fault
    monitor's flag stops it safely (and ends the run a settle time later).

    Args:
        scenario: a validated scenario with task `press`.
        meshcat: a pydrake Meshcat to draw to, or None.
    """
    start = start_elastic_task(scenario)
    builder, parts, link_start, motor_start = start.builder, start.parts, start.link_start_rad, start.motor_start_rad
    gravity_observer, momentum_observer = start.gravity_observer, start.momentum_observer
    readings = parts.readings
    controller = builder.AddNamedSystem("press_controller", press_controller(scenario, parts, link_start, motor_start))
    builder.Connect(readings.motor_angles_rad, controller.GetInputPort("motor_angles_rad"))
    builder.Connect(readings.motor_velocities_rad_per_s, controller.GetInputPort("motor_velocities_rad_per_s"))
    for port in ("external_torque_nm", "model_gravity_torque_nm"):
        builder.Connect(gravity_observer.GetOutputPort(port), controller.GetInputPort(port))
    command = controller.GetOutputPort("motor_torque_command_nm")
    builder.Connect(command, parts.drive.GetInputPort("motor_torque_command_nm"))
    monitor = add_fault_monitor(builder, scenario, parts, command)
    builder.Connect(monitor.GetOutputPort("fault"), controller.GetInputPort("fault"))
    logs = {name: controller.GetOutputPort(name) for name in ("motor_torque_command_nm", "stage")}
    logs.update(fault_logs(monitor))
    # A press holds to the end of its duration; a fault stop ends it a settle time later.
    finished = entry_in(controller.GetOutputPort("stage"), 0, (FAULT,))
    return finish(builder, scenario, parts, (gravity_observer, momentum_observer), logs, meshcat, finished=finished)


def summarize_press(scenario: Scenario, station: Station, log: dict, status: str, rtf: float) -> dict:
    """The summary of a `press` run, in the summary keys (scoring.SUMMARY_KEYS): contact is detected when the
    controller switches to pressing; the force figures are those of the hold."""
    summary = common_contact_summary(scenario, station, log, status, rtf)
    t = log["time_s"]
    truth = log["contact_truth"]
    pressing = log["stage"][:, 0] == PRESS
    force = truth[:, TRUTH["force_n"]]
    in_contact = force > 0
    summary.update(fault_summary(scenario, log))
    if (log["stage"][:, 0] == FAULT).any() and status == "ok":
        summary["status"] = "fault_stop"
    summary.update(
        contact_detected=bool(pressing.any()),
        first_contact_time_s=at_first(t, pressing),
        contact_force_setpoint_n=scenario.spec.force_setpoint_n,
    )
    if in_contact.any():
        # The hold: the second half of the time spent pressing, once the force has settled.
        hold = np.flatnonzero(pressing & in_contact)
        hold = hold[len(hold) // 2 :] if len(hold) else np.flatnonzero(in_contact)
        summary["mean_contact_force_n"] = float(force[hold].mean())
        summary["contact_points_true_m"] = [truth[hold, TRUTH["centre_of_pressure_W"]].mean(axis=0).tolist()]
        k = true_stiffness_at(station, log, int(hold[-1]))
        summary["stiffness_true_n_per_m"] = k
        summary["classification_true"] = true_class(k)
    return summary


def plot_press(log: dict, summary: dict, out_dir, station: Station) -> list:
    """Elbow and shoulder torques (reading, true spring torque, external estimate), the true
    contact force against its set value, and the joint angles."""
    t = log["time_s"]
    labels, pressing = station.arm.description.joint_labels, station.arm.description.pressing_joint
    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    ax = axes[0]
    for j, style in ((0, "C0"), (pressing, "C1")):
        ax.plot(t, log["measured_torque_nm"][:, j], style, label=f"{labels[j]}: reading")
        ax.plot(t, log["spring_torque_nm"][:, j], style + "--", lw=1, label=f"{labels[j]}: true spring torque")
        ax.plot(t, log["external_torque_nm"][:, j], style + ":", label=f"{labels[j]}: external (estimate)")
    ax.set_ylabel("torque [Nm]")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("Torque sensors")
    ax = axes[1]
    ax.plot(t, true_force_n(log), "C3", label="contact force (truth)")
    setpoint = summary.get("contact_force_setpoint_n")
    if setpoint:
        ax.axhline(setpoint, color="k", ls="--", lw=1, label="set force")
    if summary.get("first_contact_time_s") is not None:
        ax.axvline(summary["first_contact_time_s"], color="C2", lw=1, label="contact detected")
    ax.set_ylabel("force [N]")
    ax.legend(fontsize=8)
    ax = axes[2]
    ax.plot(t, np.degrees(log["motor_angles_rad"][:, pressing]), "C1", label=f"{labels[pressing]}: motor angle (encoder)")
    ax.set_ylabel("angle [deg]")
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=8)
    path = save_figure(fig, Path(out_dir) / "press.png", dpi=110)
    return [path]


TASK = Task(
    name="press",
    section="press",
    spec_type=PressSpec,
    check_spec=check_press_spec,
    build=build_press,
    summarize=summarize_press,
    plot=plot_press,
    arms=("tsetserukou",),
    shipped_scenario="press_sponge.yaml",
    monitors_faults=True,
)
