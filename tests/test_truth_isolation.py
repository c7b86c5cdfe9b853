"""Truth stays out of reach: in every shipped diagram, the plant's contact results feed only the
truth system, and the truth system's output feeds only loggers. Perception and control see the
arm's sensors, never the plant's contact results."""

import pytest
from pydrake.systems.primitives import VectorLogSink

from tactile_drake.core.scenario import load_scenario
from tactile_drake.runs.diagrams import build_station, shipped_scenarios
from tactile_drake.world.truth import TRUTH_SIZE, ContactTruth


def readers_of(diagram, system, port_name: str) -> list:
    """The (system, input port name) pairs that the output `port_name` of `system` feeds."""
    source = system.GetOutputPort(port_name).get_index()
    return [
        (reader, reader.get_input_port(int(index)).get_name())
        for (reader, index), (writer, output) in diagram.connection_map().items()
        if writer is system and output == source
    ]


def truth_leaks(station) -> list:
    """Every connection that carries ground truth into something but a logger or the truth
    system, as 'writer.port -> reader.port' strings."""
    diagram, plant = station.diagram, station.plant
    leaks = []
    for reader, port in readers_of(diagram, plant, "contact_results"):
        if not isinstance(reader, ContactTruth):
            leaks.append(f"plant.contact_results -> {reader.get_name()}.{port}")
    truths = [s for s in diagram.GetSystems() if isinstance(s, ContactTruth)]
    for truth in truths:
        for reader, port in readers_of(diagram, truth, "truth"):
            if not isinstance(reader, VectorLogSink):
                leaks.append(f"{truth.get_name()}.truth -> {reader.get_name()}.{port}")
    return leaks


@pytest.mark.parametrize("name", sorted(shipped_scenarios()))
def test_truth_feeds_only_loggers(name):
    station = build_station(load_scenario(shipped_scenarios()[name]))
    assert any(isinstance(s, ContactTruth) for s in station.diagram.GetSystems())
    assert truth_leaks(station) == []


def test_a_controller_wired_to_the_truth_is_caught():
    """The check can fail: a diagram whose truth feeds a controller is reported."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import Gain

    from tactile_drake.core.station import add_elastic_arm_plant, add_observers, finish

    scenario = load_scenario(shipped_scenarios()["press"])
    builder = DiagramBuilder()
    parts = add_elastic_arm_plant(builder, scenario)
    observers = add_observers(builder, scenario, parts)
    sneaky = builder.AddNamedSystem("sneaky_controller", Gain(1.0, size=TRUTH_SIZE))
    builder.Connect(parts.truth.GetOutputPort("truth"), sneaky.get_input_port())
    builder.Connect(parts.encoders.GetOutputPort("motor_angles_rad"), parts.drive.GetInputPort("motor_torque_command_nm"))
    station = finish(builder, scenario, parts, observers, {}, None)
    assert truth_leaks(station) == ["contact_truth.truth -> sneaky_controller.u0"]


def writers_to(diagram, system) -> dict:
    """Input port name of `system` -> the system that feeds it."""
    return {system.get_input_port(int(index)).get_name(): writer for (reader, index), (writer, _) in diagram.connection_map().items() if reader is system}


@pytest.mark.parametrize("name", ["press", "stiffness_probe", "tactile_avoidance"])
def test_the_fault_monitor_reads_what_a_controller_has(name):
    """With a fault injected, the monitor reads the (faulty) encoders and torque sensors and
    the controller's own command: not the plant, its contacts, the truth nor the fault's spec
    (which only the injection block holds); and truth still feeds only the loggers."""
    from tactile_drake.core.scenario import FaultSpec
    from tactile_drake.hardware.sensor_fault_injector import SensorFaults
    from tactile_drake.perception.fault_monitor import FaultMonitor

    scenario = load_scenario(shipped_scenarios()[name])
    scenario.faults = [FaultSpec(kind="stuck", joint=3, start_s=1.0)]
    station = build_station(scenario)
    (monitor,) = [s for s in station.diagram.GetSystems() if isinstance(s, FaultMonitor)]
    writers = writers_to(station.diagram, monitor)
    assert isinstance(writers["motor_angles_rad"], SensorFaults) and isinstance(writers["measured_torque_nm"], SensorFaults)
    assert writers["motor_torque_command_nm"].get_name().endswith("controller")
    (faults,) = [s for s in station.diagram.GetSystems() if isinstance(s, SensorFaults)]
    assert {type(w).__name__ for w in writers_to(station.diagram, faults).values()} == {"TorqueSensor", "Encoders"}
    assert truth_leaks(station) == []
