"""The parts every task's diagram shares: the arm's plant (built from its description in
`tactile_drake/arms/`) with its springs, drives and sensors; the observers; the line contact
locator; the loggers; and the built `Station` a runner reads. Each task's builder
(`tasks/<task>.py`) puts its controllers between these."""

import dataclasses
import typing

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.geometry import ProximityProperties, RoleAssign
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder, LogVectorOutput, MatrixGain, RandomSource, ZeroOrderHold

from tactile_drake.arms.elastic import ElasticArm, elastic_arm
from tactile_drake.arms.parse import add_arm
from tactile_drake.core.scenario import Scenario
from tactile_drake.hardware.elastic_joint_encoders import elastic_joint_encoders
from tactile_drake.hardware.encoder_hold import SampledEncoders
from tactile_drake.hardware.motor_drive import motor_drive
from tactile_drake.hardware.sensor_fault_injector import SensorFaults
from tactile_drake.hardware.sensor_model import TorqueSensorModel, calibration_curve
from tactile_drake.hardware.hardware_diagram import HardwareDiagram
from tactile_drake.hardware.torque_sensor import spring_force_matrix, torque_sensor
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.fault_monitor import FaultMonitor, fault_detection_params
from tactile_drake.perception.gravity_observer import GravityObserver
from tactile_drake.perception.line_contact_location import PAIR_TURN_RAD
from tactile_drake.perception.line_contact_locator import MIN_TURN_RAD, LineContactLocator
from tactile_drake.perception.momentum_observer import MomentumObserver
from tactile_drake.perception.stiffness import torque_sigma_nm
from tactile_drake.perception.torque_linearizer import torque_linearizer
from tactile_drake.world.objects import add_object
from tactile_drake.world.truth import ContactTruth


@dataclasses.dataclass
class Station:
    """A built task diagram and the handles a runner needs."""

    diagram: Diagram
    plant: object  # MultibodyPlant
    arm: object  # ElasticArm or RigidArm (arms/elastic.py, arms/rigid.py)
    objects: list  # of PlacedObject
    loggers: dict  # signal name -> VectorLogSink
    visualizer: object = None  # MeshcatVisualizer, where a Meshcat was given
    final_ports: dict = dataclasses.field(default_factory=dict)  # name -> port read once, at the end
    # (root context) -> whether the task is over (its terminal stage reached); None for a task
    # that runs its whole duration. The simulation stops a settle time after it first holds.
    finished: typing.Callable | None = None
    # The link angles the task means to reach (rad), checked clear of the objects before a run;
    # None for a task without one.
    target_link_angles_rad: np.ndarray | None = None


@dataclasses.dataclass(frozen=True)
class SensorReadings:
    """The ports every perception and control block reads the arm's sensors from: the torque
    sensors' and the encoders' own, or, where the scenario injects faults, the fault block's."""

    measured_torque_nm: object  # OutputPort, N m
    motor_angles_rad: object  # OutputPort, rad
    motor_velocities_rad_per_s: object  # OutputPort, rad/s
    # What the logs record of the torque readings: the reading the updates at t_k read, at
    # t_k+1 (`logged_torque_port`).
    logged_torque_nm: object = None  # OutputPort, N m


@dataclasses.dataclass(frozen=True)
class ArmParts:
    """The elastic arm's plant and the systems round it that every task wires its own to."""

    plant: object  # MultibodyPlant
    scene_graph: object  # SceneGraph
    arm: ElasticArm
    objects: list  # of PlacedObject
    sensor: HardwareDiagram  # torque_sensor: measured_torque_nm, spring_torque_nm
    encoders: SampledEncoders  # elastic_joint_encoders
    drive: HardwareDiagram  # motor_drive: actuation, friction_generalized_force
    truth: ContactTruth  # the plant's contact results, for the logs and scores only
    model: ArmModel  # the one model of the arm that every system of the diagram evaluates
    readings: SensorReadings  # what the observers and controllers read (faults and all)
    sensor_model: TorqueSensorModel  # the torque sensors' rating


def add_elastic_plant(builder: DiagramBuilder, scenario: Scenario):
    """The plant alone (`scenario.plant_config`; the arm's default: SAP, hydroelastic contact):
    the elastic arm and the scenario's objects, finalized. Returns (plant, scene_graph, ElasticArm, objects); the task's diagram and the
    bench's stock stand-in (`bench/stock_stand_in.py`) both build on it."""
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    instance = add_arm(plant, scenario.arm)
    scale_resolution_hints(plant, scene_graph, instance, scenario.contact_resolution_scale)
    objects = [add_object(plant, spec, scenario.contact_resolution_scale) for spec in scenario.objects]
    plant.Finalize()
    return plant, scene_graph, elastic_arm(plant, instance), objects


def add_elastic_arm_plant(builder: DiagramBuilder, scenario: Scenario) -> ArmParts:
    """The plant with the arm and the scenario's objects, its springs, drives and sensors."""
    plant, scene_graph, arm, objects = add_elastic_plant(builder, scenario)
    instance = arm.model_instance

    sensor_spec = scenario.sensor
    sensor_model = TorqueSensorModel(
        full_scale_nm=arm.params.sensor_full_scale_nm,
        nonlinearity_fraction=sensor_spec.nonlinearity_fraction_of_full_scale,
        noise_fraction=sensor_spec.noise_fraction_of_full_scale,
        quantization_bits=sensor_spec.quantization_bits,
        saturate=sensor_spec.saturate,
    )
    sensor = builder.AddSystem(torque_sensor(arm, sensor_model))
    noise = builder.AddNamedSystem(
        "sensor_noise",
        RandomSource(RandomDistribution.kGaussian, arm.num_joints, sensor_spec.period_s),
    )
    encoders = builder.AddSystem(elastic_joint_encoders(arm, sensor_spec.period_s, plant.GetDefaultPositions()))
    drive = builder.AddSystem(motor_drive(arm))
    forces = builder.AddNamedSystem("generalized_force_sum", Adder(2, arm.num_velocities))
    truth = builder.AddNamedSystem("contact_truth", ContactTruth(plant, instance))

    state = plant.get_state_output_port()
    builder.Connect(state, sensor.GetInputPort("plant_state"))
    builder.Connect(noise.get_output_port(0), sensor.GetInputPort("noise"))
    builder.Connect(state, encoders.GetInputPort("plant_state"))
    builder.Connect(state, drive.GetInputPort("plant_state"))
    # The spring members couple each motor to its link: linear in the state, a C++ MatrixGain
    # evaluated at every plant step.
    springs = builder.AddNamedSystem("spring_members", MatrixGain(spring_force_matrix(arm)))
    builder.Connect(state, springs.get_input_port())
    builder.Connect(springs.get_output_port(), forces.get_input_port(0))
    builder.Connect(drive.GetOutputPort("friction_generalized_force"), forces.get_input_port(1))
    builder.Connect(forces.get_output_port(), plant.get_applied_generalized_force_input_port())
    builder.Connect(drive.GetOutputPort("actuation"), plant.get_actuation_input_port())
    builder.Connect(plant.get_contact_results_output_port(), truth.GetInputPort("contact_results"))
    readings = add_sensor_faults(builder, scenario, sensor, encoders, sensor_model)
    return ArmParts(plant, scene_graph, arm, objects, sensor, encoders, drive, truth, ArmModel(arm.name), readings, sensor_model)


def add_sensor_faults(builder, scenario: Scenario, sensor: HardwareDiagram, encoders: SampledEncoders, sensor_model: TorqueSensorModel) -> SensorReadings:
    """The scenario's sensor faults (a SensorFaults block after the sensors), or, with none,
    the sensors' own ports: a run without faults has the diagram it always had; and the port
    the logs read the torque readings from (`logged_torque_port`)."""
    names = ("measured_torque_nm", "motor_angles_rad", "motor_velocities_rad_per_s")
    sources = dict(zip(names, (sensor.GetOutputPort(names[0]), encoders.GetOutputPort(names[1]), encoders.GetOutputPort(names[2]))))
    if scenario.faults:
        faults = builder.AddNamedSystem("sensor_faults", SensorFaults(scenario.faults, sensor_model, scenario.seed, scenario.sensor.period_s))
        for name, port in sources.items():
            builder.Connect(port, faults.GetInputPort(name))
        sources = {name: faults.GetOutputPort(name) for name in names}
    return SensorReadings(**sources, logged_torque_nm=logged_torque_port(builder, scenario, sources["measured_torque_nm"]))


def logged_torque_port(builder, scenario: Scenario, readings):
    """The port to log the torque `readings` (the port the observers read) from, so that the log
    at t_k+1 holds the reading that the discrete updates at t_k read (`torque_sensor` says why):
    `readings` itself where the plant steps in the unrestricted updates
    (MultibodyPlantConfig.use_sampled_output_ports) and no fault is injected; else a
    ZeroOrderHold of it, which samples it in those updates (C++, feeding the logger alone; it
    reads zero at t = 0, before the first). With faults, the fault block's reading moves with
    the time (a drift, and a fault's own noise and lost samples, drawn per sample), which a
    logger's publish at t_k+1 would see a step on."""
    if scenario.plant_config.use_sampled_output_ports and not scenario.faults:
        return readings
    return held_for_log(builder, "measured_torque_as_read", readings, scenario.sensor.period_s)


def held_for_log(builder, name: str, port, period_s: float):
    """The output of a ZeroOrderHold (C++) named `name` that samples `port` every `period_s` in
    the discrete updates, for a logger: a log of it holds at t_k+1 the value that those updates
    read at t_k. A log of `port` itself holds the value at the publish instead, which is another
    where the value moves with the time or the state between the updates (the fault block's
    reading; a sensor that the plant, stepping faster than its reader, moves on). It reads zero
    at t = 0, before the first update."""
    hold = builder.AddNamedSystem(name, ZeroOrderHold(period_s, port.size()))
    builder.Connect(port, hold.get_input_port())
    return hold.get_output_port()


def add_fault_monitor(builder, scenario: Scenario, parts: ArmParts, motor_command) -> FaultMonitor:
    """The FaultMonitor on the readings and the controller's `motor_command` port (N m)."""
    params = fault_detection_params(parts.model, parts.sensor_model, scenario.sensor.period_s)
    monitor = builder.AddNamedSystem("fault_monitor", FaultMonitor(parts.model, params))
    builder.Connect(parts.readings.motor_angles_rad, monitor.GetInputPort("motor_angles_rad"))
    builder.Connect(parts.readings.measured_torque_nm, monitor.GetInputPort("measured_torque_nm"))
    builder.Connect(motor_command, monitor.GetInputPort("motor_torque_command_nm"))
    return monitor


def fault_logs(monitor: FaultMonitor) -> dict:
    """The monitor's outputs to log (the summary's fault_detected, fault_detected_time_s)."""
    return {name: monitor.GetOutputPort(name) for name in ("fault", "fault_kind", "fault_joint", "fault_time_s")}


def scale_resolution_hints(plant, scene_graph, instance, scale: float) -> None:
    """Multiplies the hydroelastic resolution hint of every collision geometry of the model
    `instance` by `scale` (before Finalize); 1 leaves the model file's."""
    if scale == 1.0:
        return
    inspector = scene_graph.model_inspector()
    for index in plant.GetBodyIndices(instance):
        for geometry in plant.GetCollisionGeometriesForBody(plant.get_body(index)):
            props = ProximityProperties(inspector.GetProximityProperties(geometry))
            if props.HasProperty("hydroelastic", "resolution_hint"):
                props.UpdateProperty("hydroelastic", "resolution_hint", scale * props.GetProperty("hydroelastic", "resolution_hint"))
                scene_graph.AssignRole(plant.get_source_id(), geometry, props, RoleAssign.kReplace)


def add_observers(builder, scenario: Scenario, parts: ArmParts):
    """The gravity and momentum observers, on the encoders and the torque sensors' readings, the
    latter through their bench calibration curve where the scenario says so
    (`sensor.calibration_curve`; `torque_linearizer`), at the sensors' rate: their flags are the
    contact detection, whose latency adds to an impact's force."""
    period, readings = scenario.sensor.period_s, parts.readings
    torque = readings.measured_torque_nm
    if scenario.sensor.calibration_curve:
        model = parts.sensor_model
        curves = [calibration_curve(model, joint) for joint in range(len(model.full_scale_nm))]
        linearizer = builder.AddNamedSystem("torque_calibration", torque_linearizer(model.full_scale_nm, curves))
        builder.Connect(torque, linearizer.get_input_port())
        torque = linearizer.get_output_port()
    observers = []
    for name, system in (
        ("gravity_observer", GravityObserver(parts.model, period_s=period)),
        ("momentum_observer", MomentumObserver(parts.model, period_s=period)),
    ):
        observer = builder.AddNamedSystem(name, system)
        builder.Connect(readings.motor_angles_rad, observer.GetInputPort("motor_angles_rad"))
        builder.Connect(torque, observer.GetInputPort("measured_torque_nm"))
        observers.append(observer)
    return observers


def log_common(builder, period, parts: ArmParts, gravity_observer, momentum_observer) -> dict:
    """Loggers of the signals every task records (the readings as the controllers get them)."""
    signals = {
        "plant_state": parts.plant.get_state_output_port(),
        "measured_torque_nm": parts.readings.logged_torque_nm,
        "spring_torque_nm": parts.sensor.GetOutputPort("spring_torque_nm"),
        "motor_angles_rad": parts.readings.motor_angles_rad,
        "external_torque_nm": gravity_observer.GetOutputPort("external_torque_nm"),
        "model_gravity_torque_nm": gravity_observer.GetOutputPort("model_gravity_torque_nm"),
        "contact_flags": gravity_observer.GetOutputPort("contact_flags"),
        "torque_rate_nm_per_s": gravity_observer.GetOutputPort("torque_rate_nm_per_s"),
        "impact": gravity_observer.GetOutputPort("impact"),
        "momentum_external_torque_nm": momentum_observer.GetOutputPort("external_torque_nm"),
        "momentum_contact_flags": momentum_observer.GetOutputPort("contact_flags"),
        "motor_command_nm": parts.drive.GetOutputPort("actuation"),
        "contact_truth": parts.truth.GetOutputPort("truth"),
    }
    loggers = {}
    log_ports(builder, loggers, signals, period)
    return loggers


def log_ports(builder, loggers: dict, ports: dict, period_s: float) -> None:
    """Adds a logger of each named port to `loggers`."""
    for name, port in ports.items():
        loggers[name] = LogVectorOutput(port, builder, period_s)
        loggers[name].set_name(f"log_{name}")


def finish(builder, scenario, parts: ArmParts, observers, logs: dict, meshcat, final_ports: dict | None = None, finished=None) -> Station:
    """The end of every task's builder: the loggers (those of every task, then the task's own
    `logs`, name -> port), Meshcat (where given), the build and its name. `final_ports` (name ->
    port) are read once, at the end of the run; `finished` says when the task is over
    (`entry_in`), None to run the whole duration."""
    period = scenario.sensor.period_s
    loggers = log_common(builder, period, parts, *observers)
    log_ports(builder, loggers, logs, period)
    return built_station(builder, scenario, parts.plant, parts.scene_graph, parts.arm, parts.objects, loggers, meshcat, final_ports=final_ports, finished=finished)


def built_station(builder, scenario, plant, scene_graph, arm, objects, loggers: dict, meshcat, camera=None, final_ports: dict | None = None, finished=None) -> Station:
    """The end of any task's builder, whatever its arm: Meshcat (where given; `camera` is a
    (position, target) pair in metres, or None for the default view), the build, its name
    (`<task>_<arm>`) and the Station."""
    visualizer = None
    if meshcat is not None:
        from tactile_drake.core.visualization import add_meshcat

        visualizer = add_meshcat(builder, plant, scene_graph, meshcat)
        if camera is not None:
            meshcat.SetCameraPose(*camera)
    diagram = builder.Build()
    diagram.set_name(f"{scenario.task}_{scenario.arm}")
    return Station(diagram, plant, arm, objects, loggers, visualizer, dict(final_ports or {}), finished)


def any_finished(*tests):
    """A Station's `finished` test that holds when any of `tests` (None ignored) does."""
    tests = [test for test in tests if test is not None]
    return lambda root_context: any(test(root_context) for test in tests)


def entry_in(port, index: int, values):
    """A Station's `finished` test: entry `index` of the vector output `port` is one of `values`
    (a stage, a done flag)."""
    system, wanted = port.get_system(), frozenset(float(v) for v in values)

    def finished(root_context) -> bool:
        return float(port.Eval(system.GetMyContextFromRoot(root_context))[index]) in wanted

    return finished


def set_resting_start(parts: ArmParts, link_angles_rad) -> np.ndarray:
    """Default state: links at `link_angles_rad`, each motor ahead by the spring deflection that
    carries the model gravity torque, so the arm starts at rest. Returns the motor angles."""
    plant, arm = parts.plant, parts.arm
    deflection = parts.model.torque_nm(link_angles_rad) / arm.params.spring_stiffness_nm_per_rad
    motor_angles = np.asarray(link_angles_rad) + deflection
    for i, name in enumerate(arm.params.joint_names):
        plant.GetJointByName(name, arm.model_instance).set_default_angle(link_angles_rad[i])
        plant.GetJointByName(name + "_motor", arm.model_instance).set_default_angle(motor_angles[i])
    parts.encoders.set_start_positions(plant.GetDefaultPositions())  # their first reading
    return motor_angles


@dataclasses.dataclass
class ElasticTaskStart:
    """What every task on the elastic arm begins with (`start_elastic_task`)."""

    builder: DiagramBuilder
    parts: ArmParts
    link_start_rad: np.ndarray  # the links' angles at t = 0
    motor_start_rad: np.ndarray  # the motors', ahead by the springs' deflection under gravity
    gravity_observer: object  # GravityObserver
    momentum_observer: object  # MomentumObserver


def start_elastic_task(scenario: Scenario) -> ElasticTaskStart:
    """A builder with the elastic arm's plant, its sensors and the two observers, the arm at
    rest at its task section's `start_angles_deg`."""
    builder = DiagramBuilder()
    parts = add_elastic_arm_plant(builder, scenario)
    link_start = np.radians(scenario.spec.start_angles_deg)
    motor_start = set_resting_start(parts, link_start)
    gravity_observer, momentum_observer = add_observers(builder, scenario, parts)
    return ElasticTaskStart(builder, parts, link_start, motor_start, gravity_observer, momentum_observer)


def add_line_locator(builder, name: str, model: ArmModel, period_s: float, link_angles, contact, push_direction, min_turn_rad=MIN_TURN_RAD, pair_turn_rad=PAIR_TURN_RAD):
    """The LineContactLocator (seed 000 III-C) on the link angles, gathering while `contact`
    is 1, each line moved against `push_direction`, a point every `min_turn_rad` of turn from
    lines `pair_turn_rad` apart."""
    lines = builder.AddNamedSystem(name, LineContactLocator(model, period_s, min_turn_rad, pair_turn_rad))
    builder.Connect(link_angles, lines.GetInputPort("link_angles_rad"))
    builder.Connect(contact, lines.GetInputPort("contact"))
    builder.Connect(push_direction, lines.GetInputPort("push_direction"))
    return lines


def measuring_torque_sigma_nm(arm: ElasticArm, sensor) -> float:
    """The pressing joint's torque reading's standard deviation under the scenario's sensors
    (`sensor`, a SensorSpec): white noise and quantisation (stiffness.torque_sigma_nm)."""
    full_scale = float(arm.params.sensor_full_scale_nm[arm.description.pressing_joint])
    return torque_sigma_nm(full_scale, sensor.noise_fraction_of_full_scale, sensor.quantization_bits)
