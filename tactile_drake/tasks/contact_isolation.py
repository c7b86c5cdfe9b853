"""The `contact_isolation` task: an arm from its own model file (the Franka Panda) holds a pose
while pushing bodies meet it at chosen links, points and times; its joint-torque sensors and a
momentum observer detect each contact and name the touched link, the isolator locates it, and
(with `press_back_m`) the arm presses back into each located contact and measures its
stiffness. Its diagram, its summary and its plot.

The arm's perception reads the encoders and the joint-torque sensors only
(`perception.rigid_momentum_observer`); the pushers and the plant's contact results are the
world's and go to the logs and the scores.
"""

import functools
from pathlib import Path

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, MatrixGain, Multiplexer, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from tactile_drake.arms import arm_description
from tactile_drake.arms.parse import add_arm, arm_model_plant, exclude_self_collisions
from tactile_drake.arms.rigid import rigid_arm
from tactile_drake.base.plotting import pyplot, save_figure
from tactile_drake.core.scenario import Scenario, ScenarioError
from tactile_drake.core.scoring import at_first, base_summary
from tactile_drake.core.station import Station, built_station, log_ports
from tactile_drake.control.press_back import PressBackParams
from tactile_drake.control.press_back_controller import PressBackController
from tactile_drake.hardware.direct_drive_encoders import joint_encoders
from tactile_drake.hardware.joint_torque_sensors import joint_torque_sensors
from tactile_drake.hardware.sensor_model import TorqueSensorModel
from tactile_drake.perception.contact_point_isolator import ContactPointIsolator
from tactile_drake.perception.link_surface import link_surfaces
from tactile_drake.perception.press_stiffness_estimator import PressStiffnessEstimator
from tactile_drake.perception.rigid_arm_dynamics import RigidArmDynamics
from tactile_drake.perception.rigid_momentum_observer import RigidMomentumObserver
from tactile_drake.tasks import Task
from tactile_drake.tasks.contact_isolation_scores import SURFACE_SPACING_M, false_alarms, push_figures
from tactile_drake.tasks.contact_isolation_spec import ContactIsolationSpec, check_contact_isolation_spec
from tactile_drake.world.arm_surface import ARM_MESH_RESOLUTION_M, make_arm_rigid_hydroelastic
from tactile_drake.world.pushers import Push, add_pusher, pusher_gains, pusher_target_m, surface_entry_m
from tactile_drake.world.truth import TRUTH, ContactTruth

# The pushing spheres' mesh (a 2 cm sphere: eight cells across).
PUSHER_MESH_RESOLUTION_M = 0.005
# The contact point's search rate (its surface spacing: contact_isolation_scores), s, and the
# spacing of the surface it refines a single point on, m (a quarter of the search's).
ISOLATION_PERIOD_S = 0.05
FINE_SURFACE_SPACING_M = 0.0025


def pushes_of(spec: ContactIsolationSpec) -> list:
    """The spec's pushes as `world.pushers.Push`es, named push_0, push_1, ..."""
    return [
        Push(f"push_{i}", p.link, np.array(p.point_m, dtype=float), np.array(p.direction, dtype=float), p.start_s, p.duration_s, p.press_m, p.approach_m, p.ramp_s, p.radius_m, p.material, p.stiffness_n_per_m)
        for i, p in enumerate(spec.pushes)
    ]


def torque_sensor_model(scenario: Scenario, arm) -> TorqueSensorModel:
    """The arm's joint-torque sensors: full scale its rated joint torques, the scenario's
    `sensor:` fractions and bits."""
    s = scenario.sensor
    return TorqueSensorModel(np.array(arm.description.joint_torque_limits_nm, dtype=float), s.nonlinearity_fraction_of_full_scale, s.noise_fraction_of_full_scale, s.quantization_bits, s.saturate)


def surface_entries_W(scenario: Scenario, pushes, pose_rad) -> list:
    """Where each push's line enters its link's collision surface, in the world, with the arm
    at `pose_rad` (`world.pushers.surface_entry_m` on Drake's signed distances from a scratch
    diagram of the arm alone). ScenarioError where a line misses its link, or where the pusher
    would park inside the arm."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    instance = add_arm(plant, scenario.arm)
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant.SetPositions(plant.GetMyContextFromRoot(context), instance, pose_rad)
    plant_context = plant.GetMyContextFromRoot(context)
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(context))
    arm = {g for b in plant.GetBodyIndices(instance) for g in plant.GetCollisionGeometriesForBody(plant.get_body(b))}
    entries = []
    for i, push in enumerate(pushes):
        body = plant.GetBodyByName(push.link, instance)
        mine = set(plant.GetCollisionGeometriesForBody(body))

        def distance(p_W, geometries=mine):
            found = [d.distance for d in query.ComputeSignedDistanceToPoint(p_W, 1.0) if d.id_G in geometries]
            return min(found) if found else np.inf

        point_W = body.EvalPoseInWorld(plant_context).multiply(push.point_L)
        try:
            s = surface_entry_m(distance, point_W, push.direction_W)
        except ValueError as e:
            raise ScenarioError(f"isolation.pushes[{i}]: {e}") from None
        direction = push.direction_W / np.linalg.norm(push.direction_W)
        entry = point_W - direction * s
        park = entry - direction * (push.approach_m + push.radius_m)
        clearance = distance(park, arm) - push.radius_m
        if clearance < 0.005:
            raise ScenarioError(f"isolation.pushes[{i}]: its pusher would park {1000 * clearance:.1f} mm from the arm (5 mm at least): turn its direction or lengthen approach_m")
        entries.append(entry)
    return entries


@functools.lru_cache(maxsize=None)
def _gravity_model_plant(description):
    return arm_model_plant(description.name)[0]


def gravity_model_plant(arm_name: str):
    """The hold's model of the arm (its model file's plant), kept for the life of the process
    (Drake's InverseDynamics holds a pointer to it, not the plant itself), one per description
    (an arm a scenario re-registers under the same name gets its own)."""
    return _gravity_model_plant(arm_description(arm_name))


# The free motion's set point is sampled this often, s, and held linearly between the samples.
MOTION_SAMPLE_S = 0.005


def motion_setpoint_rad(pose_rad, amplitude_deg, period_s, times_s) -> np.ndarray:
    """The free motion's set point, (len(times), n): q_j = pose_j + amplitude_j sin(2 pi t / period_j)."""
    t = np.asarray(times_s, dtype=float)[:, None]
    return np.asarray(pose_rad, dtype=float) + np.radians(amplitude_deg) * np.sin(2.0 * np.pi * t / np.asarray(period_s, dtype=float))


def add_motion_setpoint(builder, spec: ContactIsolationSpec, pose_rad, duration_s: float):
    """K_p q_d(t) of the free motion (`motion_setpoint_rad`), a C++ TrajectorySource. Returns its port."""
    times = np.arange(0.0, duration_s + MOTION_SAMPLE_S, MOTION_SAMPLE_S)
    q = motion_setpoint_rad(pose_rad, spec.motion_amplitude_deg, spec.motion_period_s, times)
    values = (np.array(spec.stiffness_nm_per_rad) * q).T
    return builder.AddNamedSystem("motion_setpoint", TrajectorySource(PiecewisePolynomial.FirstOrderHold(times, values))).get_output_port()


def add_hold(builder, arm_name: str, spec: ContactIsolationSpec, encoders, pose_rad, setpoint_port=None):
    """tau = K_p (q_d - q) - K_d q' + g(q), of the encoders, all Drake's C++ systems (the gravity
    from the arm's model file through InverseDynamics); K_p q_d the constant K_p `pose_rad`, or
    `setpoint_port`'s (N m) where given (a press back's). Returns the Adder whose output is tau."""
    n = len(pose_rad)
    K_p, K_d = np.array(spec.stiffness_nm_per_rad), np.array(spec.damping_nm_s_per_rad)
    state = builder.AddNamedSystem("estimated_state", Multiplexer([n, n]))
    builder.Connect(encoders.GetOutputPort("joint_angles_rad"), state.get_input_port(0))
    builder.Connect(encoders.GetOutputPort("joint_velocities_rad_per_s"), state.get_input_port(1))
    gravity = builder.AddNamedSystem("model_gravity", InverseDynamics(gravity_model_plant(arm_name), InverseDynamics.InverseDynamicsMode.kGravityCompensation))
    pd = builder.AddNamedSystem("hold_pd", MatrixGain(-np.hstack([np.diag(K_p), np.diag(K_d)])))
    if setpoint_port is None:
        setpoint_port = builder.AddNamedSystem("hold_setpoint", ConstantVectorSource(K_p * pose_rad)).get_output_port()
    torque = builder.AddNamedSystem("hold_torque", Adder(3, n))
    builder.Connect(state.get_output_port(), gravity.get_input_port_estimated_state())
    builder.Connect(state.get_output_port(), pd.get_input_port())
    for k, port in enumerate((gravity.get_output_port_generalized_force(), pd.get_output_port(), setpoint_port)):
        builder.Connect(port, torque.get_input_port(k))
    return torque


def add_joint_torque_sensors(builder, applied_torque_port, model: TorqueSensorModel, period_s: float):
    """The arm's joint-torque sensors (`hardware.joint_torque_sensors`), reading
    `applied_torque_port` (the plant's net actuation, N m). Returns the sensors' diagram (its
    output port: the readings, N m)."""
    sensors = builder.AddSystem(joint_torque_sensors(model, period_s))
    builder.Connect(applied_torque_port, sensors.GetInputPort("applied_torque_nm"))
    return sensors


def add_pusher_drive(builder, plant, pusher):
    """The pusher's soft position loop along its slide (C++): u = K (x_d - x) - D x' + m g_slide."""
    K, D, mass = pusher_gains(pusher.push)
    name = pusher.push.name
    target = builder.AddNamedSystem(f"{name}_target", TrajectorySource(pusher_target_m(pusher.push)))
    spring = builder.AddNamedSystem(f"{name}_spring", MatrixGain(np.array([[K]])))
    feedback = builder.AddNamedSystem(f"{name}_feedback", MatrixGain(np.array([[-K, -D]])))
    direction = pusher.push.direction_W / np.linalg.norm(pusher.push.direction_W)
    weight = builder.AddNamedSystem(f"{name}_weight", ConstantVectorSource([mass * 9.81 * direction[2]]))
    force = builder.AddNamedSystem(f"{name}_force", Adder(3, 1))
    builder.Connect(target.get_output_port(), spring.get_input_port())
    builder.Connect(plant.get_state_output_port(pusher.instance), feedback.get_input_port())
    for k, port in enumerate((spring.get_output_port(), feedback.get_output_port(), weight.get_output_port())):
        builder.Connect(port, force.get_input_port(k))
    builder.Connect(force.get_output_port(), plant.get_actuation_input_port(pusher.instance))


def build_contact_isolation(scenario: Scenario, meshcat=None) -> Station:
    """The `contact_isolation` task (see the module docstring).

    Args:
        scenario: a validated scenario with task `contact_isolation`.
        meshcat: a pydrake Meshcat to draw to, or None.
    """
    spec = scenario.spec
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    instance = add_arm(plant, scenario.arm)
    exclude_self_collisions(plant, scene_graph, instance)
    make_arm_rigid_hydroelastic(plant, scene_graph, instance, ARM_MESH_RESOLUTION_M * scenario.contact_resolution_scale)
    pose = np.radians(spec.hold_pose_deg)
    pushes = pushes_of(spec)
    entries = surface_entries_W(scenario, pushes, pose)
    pushers = [add_pusher(plant, push, entry, PUSHER_MESH_RESOLUTION_M * scenario.contact_resolution_scale) for push, entry in zip(pushes, entries)]
    plant.Finalize()
    plant.SetDefaultPositions(instance, pose)
    arm = rigid_arm(plant, instance)
    period = scenario.sensor.period_s

    encoders = builder.AddNamedSystem("encoders", joint_encoders(arm, spec.angle_resolution_rad, spec.velocity_resolution_rad_per_s))
    builder.Connect(plant.get_state_output_port(), encoders.GetInputPort("plant_state"))
    model_error = (spec.model_mass_error, spec.model_com_error)
    dynamics = RigidArmDynamics(scenario.arm, *model_error)
    press = None
    if spec.press_back_m > 0:
        press = builder.AddNamedSystem("press_back", PressBackController(dynamics, pose, spec.stiffness_nm_per_rad, PressBackParams(press_m=spec.press_back_m), period))
    setpoint = None  # the hold's own: K_p times the pose
    if press is not None:
        setpoint = press.GetOutputPort("setpoint_torque_nm")
    elif spec.motion_amplitude_deg:
        setpoint = add_motion_setpoint(builder, spec, pose, scenario.duration_s)
    torque = add_hold(builder, scenario.arm, spec, encoders, pose, setpoint)
    builder.Connect(torque.get_output_port(), plant.get_actuation_input_port(instance))
    sensors_model = torque_sensor_model(scenario, arm)
    # The sensors read the torque the plant applied over its last step (its net actuation).
    sensors = add_joint_torque_sensors(builder, plant.get_net_actuation_output_port(instance), sensors_model, period)

    observer = builder.AddNamedSystem("momentum_observer", RigidMomentumObserver(
        dynamics,
        sensors_model.noise_fraction * sensors_model.full_scale_nm,
        spec.velocity_resolution_rad_per_s / np.sqrt(12.0),
        model_error,
        sensor_bias_nm=sensors_model.nonlinearity_fraction * sensors_model.full_scale_nm,
        gain_per_s=spec.observer_gain_per_s,
        period_s=period,
    ))
    for port in ("joint_angles_rad", "joint_velocities_rad_per_s"):
        builder.Connect(encoders.GetOutputPort(port), observer.GetInputPort(port))
    builder.Connect(sensors.GetOutputPort("measured_torque_nm"), observer.GetInputPort("measured_torque_nm"))
    isolator = builder.AddNamedSystem("contact_point_isolator", ContactPointIsolator(
        dynamics, link_surfaces(scenario.arm, SURFACE_SPACING_M), period_s=ISOLATION_PERIOD_S,
        fine_surfaces=link_surfaces(scenario.arm, FINE_SURFACE_SPACING_M), spacing_m=SURFACE_SPACING_M,
    ))
    builder.Connect(encoders.GetOutputPort("joint_angles_rad"), isolator.GetInputPort("joint_angles_rad"))
    for port in ("contact_torque_nm", "contact_threshold_nm", "touched_link", "contact"):
        builder.Connect(observer.GetOutputPort(port), isolator.GetInputPort(port))
    press_logs = {}
    if press is not None:
        builder.Connect(encoders.GetOutputPort("joint_angles_rad"), press.GetInputPort("joint_angles_rad"))
        builder.Connect(isolator.GetOutputPort("isolation"), press.GetInputPort("isolation"))
        builder.Connect(observer.GetOutputPort("contact"), press.GetInputPort("contact"))
        estimator = builder.AddNamedSystem("press_stiffness_estimator", PressStiffnessEstimator(dynamics, spec.stiffness_nm_per_rad, spec.press_back_m, spec.angle_resolution_rad, period))
        builder.Connect(encoders.GetOutputPort("joint_angles_rad"), estimator.GetInputPort("joint_angles_rad"))
        for port in ("contact_torque_nm", "contact_threshold_nm"):
            builder.Connect(observer.GetOutputPort(port), estimator.GetInputPort(port))
        builder.Connect(press.GetOutputPort("press"), estimator.GetInputPort("press"))
        press_logs = {"press": press.GetOutputPort("press"), "press_estimate": estimator.GetOutputPort("estimate")}
    for pusher in pushers:
        add_pusher_drive(builder, plant, pusher)
    truth = builder.AddNamedSystem("contact_truth", ContactTruth(plant, instance))
    builder.Connect(plant.get_contact_results_output_port(), truth.GetInputPort("contact_results"))

    loggers = {}
    log_ports(builder, loggers, {
        "plant_state": plant.get_state_output_port(instance),
        "measured_torque_nm": sensors.GetOutputPort("measured_torque_nm"),
        **{name: observer.GetOutputPort(name) for name in ("external_torque_nm", "threshold_nm", "contact_torque_nm", "contact_threshold_nm", "contact_flags", "contact", "touched_link")},
        "isolation": isolator.GetOutputPort("isolation"),
        "joint_angles_rad": encoders.GetOutputPort("joint_angles_rad"),
        "contact_truth": truth.GetOutputPort("truth"),
        # The truth's external torque: what the contacts do to the arm's joints (scores only).
        "true_external_torque_nm": plant.get_generalized_contact_forces_output_port(instance),
        **press_logs,
    }, spec.log_period_s)
    return built_station(builder, scenario, plant, scene_graph, arm, [], loggers, meshcat, camera=([1.2, -1.2, 1.0], [0.3, 0.0, 0.5]))


def summarize_contact_isolation(scenario: Scenario, station: Station, log: dict, status: str, rtf: float) -> dict:
    """The summary keys (scoring.SUMMARY_KEYS) and, per push, `push_figures`; success where every
    push that touched was detected (the scores' DETECTION_WINDOW_S after its force reached
    DETECTION_FORCE_N; a run without pushes has none), its link named no further out than
    the truth's (nearer the base only where the distal joints' torques are within their
    thresholds), and no flag was raised away from a contact (`false_alarms`); the scores are
    `tasks.contact_isolation_scores`'."""
    t = log["time_s"]
    force = log["contact_truth"][:, TRUTH["force_n"]]
    pushes = [push_figures(station, log, push) for push in pushes_of(scenario.spec)]
    summary = base_summary(scenario, status, rtf)
    touched = [p for p in pushes if p["contact_true"]]
    summary.update(
        contact_detected=bool(log["contact"][:, 0].any()),
        first_contact_time_s=at_first(t, log["contact"][:, 0] > 0),
        contact_link=[p["link"] for p in touched] or None,
        max_contact_force_n=float(force.max()),
        contact_impulse_n_s=float(force.sum() * scenario.spec.log_period_s),
        max_joint_speed_rad_per_s=float(np.abs(log["plant_state"][:, station.plant.num_positions(station.arm.model_instance):]).max()),
        pushes=pushes,
        pushes_detected=sum(bool(p.get("detected")) for p in touched),
        pushes_link_exact=sum(p.get("link_index_named") == p.get("link_index_true") for p in touched),
        false_alarm_times_s=false_alarms(log),
    )
    summary["contact_isolation_success"] = bool(
        (touched or not pushes)  # a free motion with no pushes: no flag is the success
        and all(p["detected"] and p["link_index_named"] is not None and 0 <= p["link_index_named"] <= p["link_index_true"] for p in touched)
        and not summary["false_alarm_times_s"]
    )
    return summary


def plot_contact_isolation(log: dict, summary: dict, out_dir, station: Station) -> list:
    """Per joint, the observer's external torque against the truth's and its threshold; below, the
    true contact force, and the link named against the truth's."""
    t = log["time_s"]
    n = station.arm.num_joints
    plt = pyplot()
    fig, axes = plt.subplots(n + 1, 1, figsize=(9, 2.0 * (n + 1)), sharex=True)
    for j in range(n):
        ax = axes[j]
        ax.plot(t, log["true_external_torque_nm"][:, j], "k", lw=1, label="truth (contacts)")
        ax.plot(t, log["external_torque_nm"][:, j], "C0", lw=1, label="observer")
        ax.fill_between(t, -log["threshold_nm"][:, j], log["threshold_nm"][:, j], color="0.85", label="threshold")
        ax.set_ylabel(f"{station.arm.description.joint_labels[j]}\n[N m]")
    axes[0].legend(fontsize=7, ncol=3)
    ax = axes[-1]
    ax.plot(t, log["contact_truth"][:, TRUTH["force_n"]], "C3", lw=1, label="contact force (truth) [N]")
    ax.step(t, log["touched_link"][:, 0] + 1, "C2", where="post", label="link named (1-7; 0: none)")
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=7)
    fig.suptitle(f"contact isolation on {station.arm.name}: {int(summary.get('pushes_detected') or 0)} of {len([p for p in summary.get('pushes', []) if p['contact_true']])} pushes detected, {int(summary.get('pushes_link_exact') or 0)} links exact")
    path = save_figure(fig, Path(out_dir) / "contact_isolation.png", dpi=90)
    return [path]


TASK = Task(
    name="contact_isolation",
    section="isolation",
    spec_type=ContactIsolationSpec,
    check_spec=check_contact_isolation_spec,
    build=build_contact_isolation,
    summarize=summarize_contact_isolation,
    plot=plot_contact_isolation,
    arms=("panda",),
    shipped_scenario="panda_contact_isolation.yaml",
    model_file_arms=True,
)
