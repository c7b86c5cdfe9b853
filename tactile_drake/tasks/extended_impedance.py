"""The `extended_impedance` task (seed 002, Oh, Chung and Youm, section 5): the planar 3-link arm's
tip follows one turn of a circle that crosses a stiff wall, then moves to a point 5 cm behind the
wall's surface and dwells there, while the self-motion climbs the manipulability. Its diagram,
its summary and its plots (the seed's Fig. 3 a-f).

The seed's circle: centre (0.45, 0) m, radius 0.25 m, one turn from x(0) = (0.2, 0) m under a
fifth-order time scaling over 6 s. Counterclockwise seen from +z, the tip first goes towards
-y; the path crosses the wall's surface x = 0.65 m for t = 2.67-3.33 s and reaches (0.70, 0) m,
its deepest point, at t = 3 s. The path never rests against the wall, so a straight move back
to (0.70, 0) and a dwell there follow, for a steady reading of the force.
"""

import functools
from pathlib import Path

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import RandomSource

from tactile_drake.arms.parse import add_arm
from tactile_drake.arms.planar3 import (
    PLANAR3_LINK_LENGTHS_M,
    SENSOR_JOINT,
    TIP_BODY,
    TIP_SPHERE_RADIUS_M,
)
from tactile_drake.arms.planar4 import PLANAR4_LINK_LENGTHS_M
from tactile_drake.arms.rigid import rigid_arm
from tactile_drake.base.plotting import pyplot, save_figure
from tactile_drake.control.extended_impedance_controller import (
    ExtendedImpedanceController,
    ImpedanceGains,
)
from tactile_drake.control.extended_impedance_law import (
    INERTIA,
    OPERATIONAL_SPACE,
    diagnostics_layout,
    static_contact_force_n,
)
from tactile_drake.control.redundancy import (
    extended_inertia,
    extended_jacobian,
    inertial_coupling,
    null_jacobian,
    null_space_basis,
    null_space_climb,
)
from tactile_drake.control.rigid_arm_model import PlanarArmModel
from tactile_drake.control.tip_trajectory_source import TipTrajectorySource
from tactile_drake.control.trajectories import CircleThenDwell
from tactile_drake.core.scenario import Scenario
from tactile_drake.core.scoring import at_first, base_summary, true_force_n
from tactile_drake.core.station import Station, built_station, held_for_log, log_ports
from tactile_drake.hardware.direct_drive_encoders import joint_encoders
from tactile_drake.hardware.force_torque_sensor import WristForceTorqueSensor
from tactile_drake.tasks import Task
from tactile_drake.tasks.extended_impedance_spec import ExtendedImpedanceSpec, check_extended_impedance_spec, wall_contact
from tactile_drake.world.truth import ContactTruth
from tactile_drake.world.wall_contact import (
    HYDROELASTIC,
    add_wall,
    calibrated_wall_modulus_pa,
    set_tip_contact,
)

# The wrist sensor's normal force above this counts as contact, N (20 times its noise).
CONTACT_THRESHOLD_N = 1.0
# The planar arms the task runs on, and their link lengths (joint to joint, the last to the tip
# point), m: the model files' (tests/test_redundancy.py and test_redundancy_two.py check them
# against the plants).
LINK_LENGTHS_M = {"planar3": PLANAR3_LINK_LENGTHS_M, "planar4": PLANAR4_LINK_LENGTHS_M}


def diagnostics_of(station: Station):
    """The controller's diagnostics layout for the station's arm (r = n - 2)."""
    return diagnostics_layout(station.arm.num_joints - 2)


def null_norm(signal) -> np.ndarray:
    """A null-space signal's size per sample: its magnitude for r = 1 (a column of the log), its
    Euclidean norm over the r coordinates otherwise."""
    signal = np.asarray(signal, dtype=float)
    return np.abs(signal) if signal.ndim == 1 else np.linalg.norm(signal, axis=1)


def seed_path(spec: ExtendedImpedanceSpec) -> CircleThenDwell:
    """The scenario's desired tip path."""
    return CircleThenDwell(
        center_m=np.array(spec.circle_center_m, dtype=float),
        radius_m=spec.circle_radius_m,
        start_angle_rad=np.radians(spec.start_angle_deg),
        direction=1.0 if spec.direction == "counterclockwise" else -1.0,
        turn_duration_s=spec.turn_duration_s,
        move_duration_s=spec.move_duration_s,
        dwell_point_m=np.array(spec.dwell_point_m, dtype=float),
    )


def gains_of(spec: ExtendedImpedanceSpec) -> ImpedanceGains:
    return ImpedanceGains(spec.alpha, spec.damping_n_s_per_m, spec.stiffness_n_per_m, spec.kappa, spec.beta_n_per_s, spec.desired_tip_mass_kg)


@functools.lru_cache(maxsize=8)
def initial_configuration(arm_name: str, guess_deg: tuple, start_m: tuple) -> np.ndarray:
    """The seed's initial configuration: the manipulability climbed in the null space
    (`redundancy.null_space_climb`) from the guess, the tip held at the path's start."""
    q, _ = null_space_climb(np.radians(guess_deg), PlanarArmModel(arm_name).tip_and_jacobian, np.array(start_m))
    return q


def add_arm_and_wall(builder, scenario: Scenario):
    """The plant of the task: the arm with its tip's contact geometry and the wall, finalized,
    the arm at the seed's initial configuration. Returns (plant, scene_graph, RigidArm)."""
    spec = scenario.spec
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    contact = wall_contact(scenario)
    instance = add_arm(plant, scenario.arm)
    tip = plant.GetBodyByName(TIP_BODY, instance)
    k_e = spec.contact_stiffness_n_per_m
    modulus = calibrated_wall_modulus_pa(k_e, TIP_SPHERE_RADIUS_M)[0] if contact == HYDROELASTIC else None
    set_tip_contact(plant, scene_graph, tip, contact, k_e)
    # The tip point is the sphere's centre: it meets the wall at wall_x_m when the sphere's
    # surface touches the wall's.
    add_wall(plant, spec.wall_x_m + TIP_SPHERE_RADIUS_M, contact, k_e, modulus)
    plant.Finalize()
    path = seed_path(spec)
    plant.SetDefaultPositions(instance, initial_configuration(scenario.arm, tuple(spec.initial_guess_deg), tuple(path.start_m())))
    return plant, scene_graph, rigid_arm(plant, instance)


def build_extended_impedance(scenario: Scenario, meshcat=None) -> Station:
    """The `extended_impedance` task: the arm, its wall, encoders, wrist sensor, the desired path
    and the scenario's controller (IDIC, general law or operational-space), at 250 Hz.

    Args:
        scenario: a validated scenario with task `extended_impedance`.
        meshcat: a pydrake Meshcat to draw to, or None.
    """
    spec = scenario.spec
    builder = DiagramBuilder()
    plant, scene_graph, arm = add_arm_and_wall(builder, scenario)
    instance = arm.model_instance
    path = seed_path(spec)

    period = spec.control_period_s
    encoders = builder.AddNamedSystem("encoders", joint_encoders(arm, spec.angle_resolution_rad, spec.velocity_resolution_rad_per_s))
    sensor_joint = plant.GetJointByName(SENSOR_JOINT, instance).index()
    sensor = builder.AddNamedSystem("wrist_sensor", WristForceTorqueSensor(plant, sensor_joint, spec.force_noise_n, spec.torque_noise_nm))
    noise = builder.AddNamedSystem("wrist_sensor_noise", RandomSource(RandomDistribution.kGaussian, 6, period))
    desired = builder.AddNamedSystem("tip_path", TipTrajectorySource(path))
    controller = builder.AddNamedSystem(
        "extended_impedance_controller",
        ExtendedImpedanceController(PlanarArmModel(scenario.arm, spec.model_mass_error), spec.controller, spec.weighting, gains_of(spec), period),
    )
    truth = builder.AddNamedSystem("contact_truth", ContactTruth(plant, instance))

    builder.Connect(plant.get_state_output_port(), encoders.GetInputPort("plant_state"))
    builder.Connect(plant.get_reaction_forces_output_port(), sensor.GetInputPort("reaction_forces"))
    builder.Connect(noise.get_output_port(0), sensor.GetInputPort("noise"))
    for port in ("joint_angles_rad", "joint_velocities_rad_per_s"):
        builder.Connect(encoders.GetOutputPort(port), controller.GetInputPort(port))
    builder.Connect(sensor.GetOutputPort("force_S_n"), controller.GetInputPort("force_S_n"))
    builder.Connect(desired.GetOutputPort("tip_desired"), controller.GetInputPort("tip_desired"))
    builder.Connect(controller.GetOutputPort("joint_torque_nm"), plant.get_actuation_input_port())
    builder.Connect(plant.get_contact_results_output_port(), truth.GetInputPort("contact_results"))

    loggers = {}
    log_ports(builder, loggers, {
        "plant_state": plant.get_state_output_port(),
        "tip_desired": desired.GetOutputPort("tip_desired"),
        "joint_torque_nm": controller.GetOutputPort("joint_torque_nm"),
        "diagnostics": controller.GetOutputPort("diagnostics"),
        # What the controller read at its last update: the plant steps 100 times a control
        # period, and the sensor's port moves with it between the controller's reads.
        "force_S_n": held_for_log(builder, "force_S_n_as_read", sensor.GetOutputPort("force_S_n"), period),
        "contact_truth": truth.GetOutputPort("truth"),
    }, spec.log_period_s)
    return built_station(builder, scenario, plant, scene_graph, arm, [], loggers, meshcat, camera=([0.45, -0.6, 1.3], [0.45, 0.0, 0.0]))


def true_tip_m(station: Station, log: dict) -> np.ndarray:
    """The true tip point at every logged sample (ground truth, for scores), from the plant's
    joint angles and the model file's lengths."""
    angles = np.cumsum(log["plant_state"][:, station.arm.q], axis=1)
    lengths = LINK_LENGTHS_M[station.arm.name]
    return np.stack([np.cos(angles) @ lengths, np.sin(angles) @ lengths], axis=1)


def jump_after(t, signal, t_event, window_s):
    """max |signal(t) - signal(t_event-)| over [t_event, t_event + window]: the largest change
    from the last value before the event (a vector signal, one row a sample: the change's
    Euclidean norm). None without an event."""
    if t_event is None:
        return None
    signal = np.asarray(signal, dtype=float)
    before = np.flatnonzero(t < t_event)
    after = (t >= t_event) & (t <= t_event + window_s)
    reference = signal[before[-1]] if len(before) else signal[0]
    return float(np.max(null_norm(signal[after] - reference)))


def coupling_jump_prediction(station: Station, log: dict, spec: ExtendedImpedanceSpec, t_event, window_s):
    """What Lambda_E's coupling predicts for the null velocity error's jump at an impact. The
    general law's closed loop (eq. 20, M_Ed = Lambda_E) has the null rows
    Lambda_Nx e'' + Lambda_N (e_N'' + beta_N e_N') = 0, so over an impact short against 1/beta_N
    e_N' changes by -Lambda_N^-1 Lambda_Nx times the change of e' = x_d' - x', i.e. by
    C (x' - x'(t_event-)), C = Lambda_N^-1 Lambda_Nx (r x 2) at the configuration before the
    impact (0 for W = H). Returns max |C (x'(t) - x'(t_event-))| over the window (the Euclidean
    norm for r > 1); None for the operational-space law (it has no null rows) or without an
    impact."""
    if t_event is None or spec.controller == OPERATIONAL_SPACE:
        return None
    t = log["time_s"]
    before = np.flatnonzero(t < t_event)[-1]
    terms = PlanarArmModel(station.arm.name).terms(log["plant_state"][before, station.arm.q], np.zeros(station.arm.num_joints))
    V = null_space_basis(terms.J)
    W = terms.H if spec.weighting == INERTIA else np.eye(station.arm.num_joints)
    Lambda_E = extended_inertia(extended_jacobian(terms.J, null_jacobian(V, W)), terms.H)
    C = np.linalg.solve(Lambda_E[2:, 2:], Lambda_E[2:, :2])
    velocity = log["diagnostics"][:, diagnostics_of(station)["tip_velocity_m_per_s"]]
    after = (t >= t_event) & (t <= t_event + window_s)
    return float(np.max(np.linalg.norm((velocity[after] - velocity[before]) @ C.T, axis=1)))


def plant_inertial_coupling(station: Station, log: dict, spec: ExtendedImpedanceSpec, every: int = 10) -> float | None:
    """Eq. 25 checked against the plant (a score, not the controller's own figure): Lambda_E of the
    extended Jacobian the controller builds (its null basis weighted by its W: its model's H, with
    the scenario's model error, or the identity) with the plant's own mass matrix, at every
    `every`-th logged sample; the largest `inertial_coupling`. Where the controller's model is
    the plant, W = H decouples to rounding; a model error shows here. None for the
    operational-space law (it has no null row)."""
    if spec.controller == OPERATIONAL_SPACE:
        return None
    plant, model = station.plant, PlanarArmModel(station.arm.name, spec.model_mass_error)
    context = plant.CreateDefaultContext()
    n, worst = station.arm.num_joints, 0.0
    for state in log["plant_state"][::every]:
        plant.SetPositionsAndVelocities(context, state)
        H_plant = plant.CalcMassMatrix(context)[np.ix_(station.arm.v, station.arm.v)]
        terms = model.terms(state[station.arm.q], np.zeros(n))
        W = terms.H if spec.weighting == INERTIA else np.eye(n)
        J_E = extended_jacobian(terms.J, null_jacobian(null_space_basis(terms.J), W))
        worst = max(worst, inertial_coupling(extended_inertia(J_E, H_plant), terms.J.shape[0]))
    return worst


def summarize_extended_impedance(scenario: Scenario, station: Station, log: dict, status: str, rtf: float) -> dict:
    """The summary: the summary keys (scoring.SUMMARY_KEYS) and the seed's figures (see the example's --json)."""
    spec = scenario.spec
    t = log["time_s"]
    diag = log["diagnostics"]
    layout = diagnostics_of(station)
    true_force = true_force_n(log)
    sensor_force = diag[:, layout["force_W_n"]][:, 0]  # the normal (x) force, world frame
    tip = true_tip_m(station, log)
    error = np.linalg.norm(log["tip_desired"][:, :2] - tip, axis=1)
    in_contact = true_force > 0
    t_contact = at_first(t, in_contact)
    free = (t < t_contact) if t_contact is not None else np.ones(len(t), bool)
    dwell = t >= t[-1] - spec.dwell_average_s
    formula = static_contact_force_n(spec.stiffness_n_per_m, spec.contact_stiffness_n_per_m, spec.alpha, spec.dwell_point_m[0], spec.wall_x_m)
    flagged = sensor_force > CONTACT_THRESHOLD_N
    e_N = diag[:, layout["null_velocity_error_rad_per_s"]]
    desired_N = diag[:, layout["null_velocity_desired_rad_per_s"]]
    w = spec.impact_window_s
    window = (t >= t_contact - w) & (t <= t_contact + w) if t_contact is not None else np.zeros(len(t), bool)
    summary = base_summary(scenario, status, rtf)
    summary.update(
        contact_detected=bool(flagged.any()),
        first_contact_time_s=at_first(t, flagged),
        first_contact_time_true_s=t_contact,
        contact_link=TIP_BODY if in_contact.any() else None,
        max_contact_force_n=float(true_force.max()),
        contact_impulse_n_s=float(np.sum(true_force) * spec.log_period_s),
        mean_contact_force_n=float(true_force[in_contact].mean()) if in_contact.any() else None,
        contact_force_setpoint_n=formula,  # the steady force the impedance and K_e predict
        rms_tracking_error_m=float(np.sqrt(np.mean(error[free] ** 2))),
        final_position_error_m=float(error[-1]),
        # The seed's figures.
        controller=spec.controller,
        weighting=spec.weighting,
        contact_model=wall_contact(scenario),
        time_step_s=scenario.plant_config.time_step,
        wall_x_m=spec.wall_x_m,
        free_rms_error_m=float(np.sqrt(np.mean(error[free] ** 2))),
        free_max_error_m=float(error[free].max()),
        steady_force_n=float(sensor_force[dwell].mean()),
        steady_force_true_n=float(true_force[dwell].mean()),
        steady_force_formula_n=formula,
        steady_penetration_m=float(tip[dwell, 0].mean() - spec.wall_x_m),
        peak_force_n=float(true_force.max()),
        null_velocity_error_jump=jump_after(t, e_N, t_contact, w),
        null_velocity_error_jump_coupling_prediction=coupling_jump_prediction(station, log, spec, t_contact, w),
        null_velocity_error_drift_before=jump_after(t, e_N, t_contact - w, w) if t_contact is not None else None,
        null_velocity_error_jump_inertia_coordinates=jump_after(t, desired_N - diag[:, layout["null_velocity_inertia_rad_per_s"]], t_contact, w),
        null_velocity_error_jump_identity_coordinates=jump_after(t, desired_N - diag[:, layout["null_velocity_identity_rad_per_s"]], t_contact, w),
        null_velocity_error_max_rad_per_s=float(null_norm(e_N).max()),
        manipulability_min_m2=float(diag[:, layout["manipulability_m2"]].min()),
        manipulability_range_impact_m2=[float(diag[window, layout["manipulability_m2"]].min()), float(diag[window, layout["manipulability_m2"]].max())] if window.any() else None,
        lambda_e_offdiagonal_rel=float(diag[:, layout["inertial_coupling"]].max()),
        lambda_e_offdiagonal_rel_from_plant=plant_inertial_coupling(station, log, spec),
        peak_torque_nm=float(np.abs(log["joint_torque_nm"]).max()),
    )
    return summary


def plot_extended_impedance(log: dict, summary: dict, out_dir, station: Station) -> list:
    """The seed's Fig. 3 (a-f): tip position and velocity (desired and true), the null motion
    (desired and measured x_N'), the manipulability, the joint torques and the normal contact
    force from the wrist sensor and from the truth."""
    t = log["time_s"]
    diag = log["diagnostics"]
    layout = diagnostics_of(station)
    tip = true_tip_m(station, log)
    plt = pyplot()
    fig, axes = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    ax = axes[0, 0]
    for i, (name, style) in enumerate((("x", "C0"), ("y", "C1"))):
        ax.plot(t, log["tip_desired"][:, i], style + "--", lw=1, label=f"{name}_d")
        ax.plot(t, tip[:, i], style, lw=1.2, label=f"{name} (true)")
    ax.axhline(summary["wall_x_m"], color="k", lw=0.6, ls=":", label="wall")
    ax.set_ylabel("position [m]")
    ax.set_title("(a) tip position")
    ax.legend(fontsize=7, ncol=3)
    ax = axes[0, 1]
    velocity = diag[:, layout["tip_velocity_m_per_s"]]
    for i, (name, style) in enumerate((("x'", "C0"), ("y'", "C1"))):
        ax.plot(t, log["tip_desired"][:, 2 + i], style + "--", lw=1, label=f"{name}_d")
        ax.plot(t, velocity[:, i], style, lw=1.2, label=f"{name} (encoders)")
    ax.set_ylabel("velocity [m/s]")
    ax.set_title("(b) tip velocity")
    ax.legend(fontsize=7, ncol=2)
    ax = axes[1, 0]
    measured = "null_velocity_identity_rad_per_s" if summary.get("weighting") == "identity" else "null_velocity_inertia_rad_per_s"
    desired, actual = diag[:, layout["null_velocity_desired_rad_per_s"]], diag[:, layout[measured]]
    for k, (d, a) in enumerate(zip(desired.reshape(len(t), -1).T, actual.reshape(len(t), -1).T)):
        suffix = "" if desired.ndim == 1 else f",{k + 1}"
        ax.plot(t, d, "k--" if desired.ndim == 1 else f"C{2 + 3 * k}--", lw=1, label=f"x_N{suffix}'_d")
        ax.plot(t, a, f"C{2 + 3 * k}", lw=1.2, label=f"x_N{suffix}' (unit V)")
    ax.set_ylabel("null velocity [rad/s]")
    ax.set_title("(c) null motion")
    ax.legend(fontsize=7)
    ax = axes[1, 1]
    ax.plot(t, diag[:, layout["manipulability_m2"]], "C4")
    ax.set_ylabel("m = sqrt(det J J^T) [m^2]")
    ax.set_title("(d) manipulability")
    ax = axes[2, 0]
    for j in range(station.arm.num_joints):
        ax.plot(t, log["joint_torque_nm"][:, j], lw=1, label=f"tau_{j + 1}")
    ax.set_ylabel("torque [N m]")
    ax.set_title("(e) joint torques")
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=7)
    ax = axes[2, 1]
    ax.plot(t, diag[:, layout["force_W_n"]][:, 0], "C0", lw=1, label="wrist sensor (x)")
    ax.plot(t, true_force_n(log), "C3--", lw=1, label="truth")
    ax.axhline(summary["steady_force_formula_n"], color="k", lw=0.6, ls=":", label="K_d K_e (x_d - x_w) / (K_d + alpha K_e)")
    ax.set_ylabel("normal force [N]")
    ax.set_title("(f) contact force")
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=7)
    fig.suptitle(f"extended impedance: {summary.get('controller')}, W = {'H' if summary.get('weighting') == 'inertia' else 'I'}, {summary.get('contact_model')} contact")
    path = save_figure(fig, Path(out_dir) / "extended_impedance.png", dpi=100)
    return [path]


TASK = Task(
    name="extended_impedance",
    section="extended_impedance",
    spec_type=ExtendedImpedanceSpec,
    check_spec=check_extended_impedance_spec,
    build=build_extended_impedance,
    summarize=summarize_extended_impedance,
    plot=plot_extended_impedance,
    arms=tuple(LINK_LENGTHS_M),
    shipped_scenario="extended_impedance_wall.yaml",
)
