"""One builder per task: scenario -> Diagram; and the Graphviz export of every shipped diagram."""

import dataclasses
import functools
import re
import subprocess
from pathlib import Path

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder, LogVectorOutput, MatrixGain, RandomSource
from pydrake.common import RandomDistribution

from tactile_drake.arms import ElasticArm, add_arm, elastic_arm
from tactile_drake.arm_model import ArmModel
from tactile_drake.objects import PlacedObject, add_object
from tactile_drake.scenario import Scenario
from tactile_drake.sensor_model import TorqueSensorModel
from tactile_drake.systems.contact_estimator import ESTIMATE, ESTIMATE_FIELDS, ContactEstimator, StiffnessProbeParams
from tactile_drake.systems.encoders import Encoders
from tactile_drake.systems.gravity_observer import GravityObserver
from tactile_drake.systems.line_contact_locator import LineContactLocator
from tactile_drake.systems.momentum_observer import MomentumObserver
from tactile_drake.systems.motor_drive import MotorDrive
from tactile_drake.systems.press_controller import TSETSERUKOU_PRESS_GAINS, PressController
from tactile_drake.systems.probe_controller import ProbeController, sinusoid_reference
from tactile_drake.systems.torque_sensor import TorqueSensor
from tactile_drake.truth import ContactTruth


@dataclasses.dataclass
class Station:
    """A built task diagram and the handles a runner needs."""

    diagram: Diagram
    plant: object  # MultibodyPlant
    arm: ElasticArm
    objects: list  # of PlacedObject
    loggers: dict  # signal name -> VectorLogSink
    visualizer: object = None  # MeshcatVisualizer, where a Meshcat was given
    final_ports: dict = dataclasses.field(default_factory=dict)  # name -> port read once, at the end


def _add_elastic_arm_plant(builder: DiagramBuilder, scenario: Scenario):
    """The plant with the arm and the scenario's objects, its springs, drives and sensors."""
    config = MultibodyPlantConfig(
        time_step=scenario.time_step_s,
        contact_model="hydroelastic_with_fallback",
        discrete_contact_approximation="sap",
    )
    plant, scene_graph = AddMultibodyPlant(config, builder)
    instance = add_arm(plant, scenario.arm)
    objects = [add_object(plant, spec) for spec in scenario.objects]
    plant.Finalize()
    arm = elastic_arm(plant, instance)

    sensor_spec = scenario.sensor
    sensor_model = TorqueSensorModel(
        full_scale_nm=arm.params.sensor_full_scale_nm,
        nonlinearity_fraction=sensor_spec.nonlinearity_fraction_of_full_scale,
        noise_fraction=sensor_spec.noise_fraction_of_full_scale,
        quantization_bits=sensor_spec.quantization_bits,
        saturate=sensor_spec.saturate,
    )
    sensor = builder.AddNamedSystem("torque_sensor", TorqueSensor(arm, sensor_model))
    noise = builder.AddNamedSystem(
        "sensor_noise",
        RandomSource(RandomDistribution.kGaussian, arm.num_joints, sensor_spec.period_s),
    )
    encoders = builder.AddNamedSystem("encoders", Encoders(arm, sensor_spec.period_s))
    drive = builder.AddNamedSystem("motor_drive", MotorDrive(arm))
    forces = builder.AddNamedSystem("generalized_force_sum", Adder(2, arm.num_velocities))
    truth = builder.AddNamedSystem("contact_truth", ContactTruth(plant, instance))

    state = plant.get_state_output_port()
    builder.Connect(state, sensor.GetInputPort("plant_state"))
    builder.Connect(noise.get_output_port(0), sensor.GetInputPort("noise"))
    builder.Connect(state, encoders.GetInputPort("plant_state"))
    builder.Connect(state, drive.GetInputPort("plant_state"))
    builder.Connect(sensor.GetOutputPort("generalized_force"), forces.get_input_port(0))
    builder.Connect(drive.GetOutputPort("friction_generalized_force"), forces.get_input_port(1))
    builder.Connect(forces.get_output_port(), plant.get_applied_generalized_force_input_port())
    builder.Connect(drive.GetOutputPort("actuation"), plant.get_actuation_input_port())
    builder.Connect(plant.get_contact_results_output_port(), truth.GetInputPort("contact_results"))
    return plant, scene_graph, arm, objects, sensor, encoders, drive, truth


def _add_observers(builder, scenario: Scenario, arm: ElasticArm, encoders, sensor):
    """The gravity and momentum observers, on the encoders and torque sensors."""
    period = scenario.sensor.period_s
    observers = []
    for name, system in (
        ("gravity_observer", GravityObserver(ArmModel(arm.name), period_s=period)),
        ("momentum_observer", MomentumObserver(ArmModel(arm.name), period_s=period)),
    ):
        observer = builder.AddNamedSystem(name, system)
        builder.Connect(encoders.GetOutputPort("motor_angles_rad"), observer.GetInputPort("motor_angles_rad"))
        builder.Connect(sensor.GetOutputPort("measured_torque_nm"), observer.GetInputPort("measured_torque_nm"))
        observers.append(observer)
    return observers


def _log_common(builder, period, plant, sensor, encoders, truth, gravity_observer, momentum_observer) -> dict:
    """Loggers of the signals every task records."""
    signals = {
        "plant_state": plant.get_state_output_port(),
        "measured_torque_nm": sensor.GetOutputPort("measured_torque_nm"),
        "spring_torque_nm": sensor.GetOutputPort("spring_torque_nm"),
        "motor_angles_rad": encoders.GetOutputPort("motor_angles_rad"),
        "external_torque_nm": gravity_observer.GetOutputPort("external_torque_nm"),
        "model_gravity_torque_nm": gravity_observer.GetOutputPort("model_gravity_torque_nm"),
        "contact_flags": gravity_observer.GetOutputPort("contact_flags"),
        "torque_rate_nm_per_s": gravity_observer.GetOutputPort("torque_rate_nm_per_s"),
        "impact": gravity_observer.GetOutputPort("impact"),
        "momentum_external_torque_nm": momentum_observer.GetOutputPort("external_torque_nm"),
        "momentum_contact_flags": momentum_observer.GetOutputPort("contact_flags"),
        "contact_truth": truth.GetOutputPort("truth"),
    }
    loggers = {}
    _log_ports(builder, loggers, signals, period)
    return loggers


def _log_ports(builder, loggers: dict, ports: dict, period_s: float) -> None:
    """Adds a logger of each named port to `loggers`."""
    for name, port in ports.items():
        loggers[name] = LogVectorOutput(port, builder, period_s)
        loggers[name].set_name(f"log_{name}")


def _finish(builder, scenario, plant, scene_graph, arm, objects, loggers, meshcat) -> Station:
    """Meshcat (where given), the build, the name: the end of every task's builder."""
    visualizer = None
    if meshcat is not None:
        from tactile_drake.visualization import add_meshcat

        visualizer = add_meshcat(builder, plant, scene_graph, meshcat)
    diagram = builder.Build()
    diagram.set_name(f"{scenario.task}_{scenario.arm}")
    return Station(diagram, plant, arm, objects, loggers, visualizer)


def set_resting_start(plant, arm: ElasticArm, link_angles_rad) -> np.ndarray:
    """Default state: links at `link_angles_rad`, each motor ahead by the spring deflection that
    carries the model gravity torque, so the arm starts at rest. Returns the motor angles."""
    deflection = ArmModel(arm.name).torque_nm(link_angles_rad) / arm.params.spring_stiffness_nm_per_rad
    motor_angles = np.asarray(link_angles_rad) + deflection
    for i, name in enumerate(arm.params.joint_names):
        plant.GetJointByName(name, arm.model_instance).set_default_angle(link_angles_rad[i])
        plant.GetJointByName(name + "_motor", arm.model_instance).set_default_angle(motor_angles[i])
    return motor_angles


def build_press(scenario: Scenario, meshcat=None) -> Station:
    """The `press` task: the forearm moves into an object and holds a set force.

    Args:
        scenario: a validated scenario with task `press`.
        meshcat: a pydrake Meshcat to draw to, or None.
    """
    builder = DiagramBuilder()
    plant, scene_graph, arm, objects, sensor, encoders, drive, truth = _add_elastic_arm_plant(
        builder, scenario
    )
    press = scenario.press
    link_start = np.radians(press.start_angles_deg)
    motor_start = set_resting_start(plant, arm, link_start)
    gravity_observer, momentum_observer = _add_observers(builder, scenario, arm, encoders, sensor)
    controller = builder.AddNamedSystem(
        "press_controller",
        PressController(
            arm,
            start_angles_rad=motor_start,
            approach_velocity_rad_per_s=np.radians(press.approach_velocity_deg_per_s),
            press_joint=3,
            force_setpoint_n=press.force_setpoint_n,
            contact_lever_m=press.contact_lever_m,
            contact_threshold_nm=press.contact_threshold_nm,
            hold_torque_nm=ArmModel(arm.name).torque_nm(link_start),
            period_s=scenario.sensor.period_s,
        ),
    )
    builder.Connect(encoders.GetOutputPort("motor_angles_rad"), controller.GetInputPort("motor_angles_rad"))
    builder.Connect(
        encoders.GetOutputPort("motor_velocities_rad_per_s"),
        controller.GetInputPort("motor_velocities_rad_per_s"),
    )
    for port in ("external_torque_nm", "model_gravity_torque_nm"):
        builder.Connect(gravity_observer.GetOutputPort(port), controller.GetInputPort(port))
    builder.Connect(
        controller.GetOutputPort("motor_torque_command_nm"), drive.GetInputPort("motor_torque_command_nm")
    )
    period = scenario.sensor.period_s
    loggers = _log_common(builder, period, plant, sensor, encoders, truth, gravity_observer, momentum_observer)
    _log_ports(builder, loggers, {name: controller.GetOutputPort(name) for name in ("motor_torque_command_nm", "stage")}, period)
    return _finish(builder, scenario, plant, scene_graph, arm, objects, loggers, meshcat)


def probe_estimator_params(arm: ElasticArm, scale: float) -> StiffnessProbeParams:
    """The estimator's model of the arm's stiffness: the elbow's spring (its motor angle is the
    measurement) and, at the other joints, spring and motor position loop in series."""
    k_s = arm.params.spring_stiffness_nm_per_rad
    k_p = TSETSERUKOU_PRESS_GAINS.motor_stiffness_nm_per_rad
    joint_stiffness = 1.0 / (1.0 / k_s + 1.0 / k_p)
    joint_stiffness[3] = k_s[3]
    return StiffnessProbeParams(joint=3, joint_stiffness_nm_per_rad=joint_stiffness, arm_stiffness_scale=scale)


def build_stiffness_probe(scenario: Scenario, meshcat=None, arm_stiffness_scale: float | None = None) -> Station:
    """The `stiffness_probe` task (seed 000 Fig. 3): the arm moves at constant joint velocity into
    an object; the contact estimator locates the contact and measures the object's stiffness.

    Args:
        arm_stiffness_scale: the k_r calibration; None takes the scenario's.
    """
    builder = DiagramBuilder()
    plant, scene_graph, arm, objects, sensor, encoders, drive, truth = _add_elastic_arm_plant(builder, scenario)
    probe = scenario.probe
    link_start = np.radians(probe.start_angles_deg)
    motor_start = set_resting_start(plant, arm, link_start)
    gravity_observer, momentum_observer = _add_observers(builder, scenario, arm, encoders, sensor)
    period = scenario.sensor.period_s
    scale = probe.arm_stiffness_scale if arm_stiffness_scale is None else arm_stiffness_scale
    estimator = builder.AddNamedSystem(
        "contact_estimator", ContactEstimator(ArmModel(arm.name), probe_estimator_params(arm, scale or 1.0), period)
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
            hold_torque_nm=ArmModel(arm.name).torque_nm(link_start),
            safety_torque_nm=np.full(arm.num_joints, probe.safety_torque_nm),
            period_s=period,
        ),
    )
    angles = encoders.GetOutputPort("motor_angles_rad")
    builder.Connect(angles, estimator.GetInputPort("motor_angles_rad"))
    builder.Connect(gravity_observer.GetOutputPort("external_torque_nm"), estimator.GetInputPort("external_torque_nm"))
    builder.Connect(gravity_observer.GetOutputPort("link_angles_rad"), estimator.GetInputPort("link_angles_rad"))
    builder.Connect(gravity_observer.GetOutputPort("contact"), estimator.GetInputPort("contact"))
    builder.Connect(angles, controller.GetInputPort("motor_angles_rad"))
    builder.Connect(encoders.GetOutputPort("motor_velocities_rad_per_s"), controller.GetInputPort("motor_velocities_rad_per_s"))
    for port in ("external_torque_nm", "model_gravity_torque_nm"):
        builder.Connect(gravity_observer.GetOutputPort(port), controller.GetInputPort(port))
    done = builder.AddNamedSystem("estimate_done", _selector(len(ESTIMATE_FIELDS), ESTIMATE["done"]))
    builder.Connect(estimator.GetOutputPort("estimate"), done.get_input_port())
    builder.Connect(done.get_output_port(), controller.GetInputPort("estimate_done"))
    builder.Connect(estimator.GetOutputPort("contact_distance_m"), controller.GetInputPort("contact_distance_m"))
    lines = builder.AddNamedSystem("line_contact_locator", LineContactLocator(ArmModel(arm.name), period))
    builder.Connect(gravity_observer.GetOutputPort("link_angles_rad"), lines.GetInputPort("link_angles_rad"))
    builder.Connect(controller.GetOutputPort("sliding"), lines.GetInputPort("contact"))
    builder.Connect(estimator.GetOutputPort("push_direction"), lines.GetInputPort("push_direction"))
    builder.Connect(controller.GetOutputPort("motor_torque_command_nm"), drive.GetInputPort("motor_torque_command_nm"))
    loggers = _log_common(builder, period, plant, sensor, encoders, truth, gravity_observer, momentum_observer)
    _log_ports(
        builder,
        loggers,
        {
            "estimate": estimator.GetOutputPort("estimate"),
            "contact_distance_m": estimator.GetOutputPort("contact_distance_m"),
            "motor_torque_command_nm": controller.GetOutputPort("motor_torque_command_nm"),
            "probe_phase": controller.GetOutputPort("phase"),
        },
        period,
    )
    station = _finish(builder, scenario, plant, scene_graph, arm, objects, loggers, meshcat)
    station.final_ports["line_points"] = lines.GetOutputPort("points")
    return station


def _selector(size: int, index: int):
    """A MatrixGain picking one entry of a vector."""
    gain = np.zeros((1, size))
    gain[0, index] = 1.0
    return MatrixGain(gain)


BUILDERS = {"press": build_press, "stiffness_probe": build_stiffness_probe}


def build_station(scenario: Scenario, meshcat=None, **options) -> Station:
    """The task's diagram; `options` go to its builder."""
    if scenario.task == "tactile_avoidance":
        # Its builder lives in its own module, which builds on the helpers here.
        from tactile_drake.avoidance_diagram import build_tactile_avoidance

        return build_tactile_avoidance(scenario, meshcat, **options)
    return BUILDERS[scenario.task](scenario, meshcat, **options)


def graphviz_string(diagram: Diagram) -> str:
    """The diagram's Graphviz source, one level deep (the plant and each LeafSystem a node).

    Drake names nodes by system id (`s203`, `cluster222diagram`), which depends on how many
    systems the process made before; they are renumbered in order of first appearance, and the
    edges sorted, so that the text depends on the wiring alone.
    """
    dot = diagram.GetGraphvizString(max_depth=1)
    ids = {}
    pattern = re.compile(r"\b(_|cluster|s)(\d+)(?=[a-z:\s\[]|$)", re.MULTILINE)

    def renumber(match):
        number = ids.setdefault(match.group(2), len(ids))
        return f"{match.group(1)}{number}"

    lines = pattern.sub(renumber, dot).splitlines()
    # Drake writes the edges in an order of its own (it varies from run to run): sort them.
    edges = sorted(line for line in lines if "->" in line)
    first = next(i for i, line in enumerate(lines) if "->" in line)
    others = [line for line in lines if "->" not in line]
    return "\n".join(others[:first] + edges + others[first:]) + "\n"


def shipped_scenarios() -> dict:
    """name -> scenario path of every diagram shipped in diagrams/."""
    from tactile_drake.paths import examples_dir

    scenarios = examples_dir() / "scenarios"
    return {
        "press": scenarios / "press_sponge.yaml",
        "stiffness_probe": scenarios / "stiffness_probe_wood.yaml",
        "tactile_avoidance": scenarios / "avoid_cylinder.yaml",
    }


def write_diagrams(out_dir: Path) -> list:
    """Writes `<name>.dot` and `<name>.svg` (when Graphviz's `dot` is there) for every shipped
    diagram; returns the paths written."""
    from tactile_drake.scenario import load_scenario

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, path in shipped_scenarios().items():
        station = build_station(load_scenario(path))
        dot_path = out_dir / f"{name}.dot"
        dot_path.write_text(graphviz_string(station.diagram))
        written.append(dot_path)
        svg_path = out_dir / f"{name}.svg"
        try:
            subprocess.run(["dot", "-Tsvg", str(dot_path), "-o", str(svg_path)], check=True)
            written.append(svg_path)
        except FileNotFoundError:
            print("Graphviz's `dot` is not installed: wrote the .dot files only")
    return written
