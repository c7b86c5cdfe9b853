"""Truth stays out of reach: perception and control see only what a real arm's sensors give.

A real arm's estimators and controllers know the encoders' angles, the torque sensors' and the
wrist sensor's readings, their own commands and the scenario's commands; they do not know where
the objects are, how large or how stiff they are, nor the plant's true state and contact forces.
The tests here hold every shipped diagram to that, in three checks:

1. The plant's contact results feed only the truth system, and the truth feeds only loggers
   (`truth_leaks`, the original check).
2. Every input of every perception and control system, traced back through the Drake systems
   between (gains, adders, muxes, holds, nested diagrams...) to the systems that make the
   signal, starts at a sensor, a command source or another perception or control system: never
   at the MultibodyPlant, the SceneGraph or the truth (`input_leaks`). This catches what check 1
   cannot: the plant's generalized contact forces (the true external torque), its state or a
   body pose wired into a controller.
3. No perception or control system holds, from its constructor, an object's spec (its place,
   size, material), its material, the truth, the world's SceneGraph or a MultibodyPlant of the
   world with its objects (`held_truth`); an arm-only model plant (`ArmModel`,
   `PlanarArmModel`, a Drake controller's plant for control) is what a real controller has, and
   is allowed.

Each leak is one readable line; the "is caught" tests show that each check can fail.
"""

import copy
import dataclasses
import functools
import types

import numpy as np
import pytest
from pydrake.geometry import SceneGraph_
from pydrake.multibody.plant import MultibodyPlant_
from pydrake.multibody.tree import BodyIndex, ModelInstanceIndex
from pydrake.systems.framework import Diagram, DiagramBuilder, InputPort, InputPortIndex, OutputPort, OutputPortIndex
from pydrake.systems.primitives import VectorLogSink

from tactile_drake.base.paths import examples_dir
from tactile_drake.core.scenario import Scenario
from tactile_drake.runs.diagrams import build_station, shipped_scenarios
from tactile_drake.tasks.extended_impedance_spec import ExtendedImpedanceSpec
from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.world.contact_probe import ContactProbe
from tactile_drake.world.materials import Material
from tactile_drake.world.object_spec import CustomMaterial, ObjectSpec
from tactile_drake.world.objects import PlacedObject
from tactile_drake.world.truth import TRUTH, ContactTruth

# ---------------------------------------------------------------------------------------------
# Check 1: who reads the contact results and the truth.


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


# ---------------------------------------------------------------------------------------------
# Which systems are which. A system's role is decided by the module its Python class lives in.

PERCEPTION_AND_CONTROL = ("tactile_drake.perception", "tactile_drake.control")
# Drake's stock controllers (the minimum_impedance task's InverseDynamicsController): a
# controller in role though its class is Drake's, so its inputs are checked too. As a writer it
# is transparent like any other Drake system.
DRAKE_CONTROLLERS = ("pydrake.systems.controllers",)
# The sensors, encoders, drives and fault injection: they may read the plant (they are what
# measures it); what they output is what a real arm's electronics give, so a trace stops there.
# Those made of Drake's systems (the torque sensors, the drives) are HardwareDiagrams, a class
# of this package, so that a trace stops at them too rather than going on through their gains.
HARDWARE = ("tactile_drake.hardware",)
WORLD = "tactile_drake.world"
# World systems that may feed perception or control, class name -> why. None: tactile_drake/world
# defines one System, ContactTruth (truth.py, the forbidden truth itself); objects.py and
# wall_contact.py weld fixed geometry to the world body (nothing commands an object's motion),
# and contact_probe.py, materials.py and outline.py are off-line definitions of stiffness and
# true outlines for the scores. Any other world system reached is reported as a leak.
WORLD_SOURCES_ALLOWED: dict = {}


def _in_package(system_or_type, packages) -> bool:
    module = (system_or_type if isinstance(system_or_type, type) else type(system_or_type)).__module__
    return any(module == p or module.startswith(p + ".") for p in packages)


def is_plant(obj) -> bool:
    return isinstance(obj, tuple(MultibodyPlant_[p] for p in MultibodyPlant_.param_list))


def is_scene_graph(obj) -> bool:
    return isinstance(obj, tuple(SceneGraph_[p] for p in SceneGraph_.param_list))


def is_checked(system) -> bool:
    """Perception and control: the systems whose inputs and constructor arguments are checked."""
    return _in_package(system, PERCEPTION_AND_CONTROL + DRAKE_CONTROLLERS)


def role(system) -> str:
    """How a trace treats a system it reaches through an output port:
    'forbidden' (the plant, the SceneGraph, the truth, any other world system not allowed),
    'allowed' (hardware, perception, control: the trace stops there),
    'unclassified' (a tactile_drake system of another layer: someone must decide; reported),
    'transparent' (any Drake system: a gain, an adder, a hold, a source of constants, a nested
    diagram; the trace goes on through all of its inputs, and one without inputs is a source
    of constants, trajectories or noise, allowed)."""
    if is_plant(system) or is_scene_graph(system) or isinstance(system, ContactTruth):
        return "forbidden"
    if _in_package(system, (WORLD,)):
        return "allowed" if type(system).__name__ in WORLD_SOURCES_ALLOWED else "forbidden"
    if _in_package(system, HARDWARE + PERCEPTION_AND_CONTROL):
        return "allowed"
    if _in_package(system, ("tactile_drake",)):
        return "unclassified"
    return "transparent"


# ---------------------------------------------------------------------------------------------
# Check 2: trace every input of every perception and control system to its sources.


class Wiring:
    """A built diagram's wiring, nested diagrams included: who feeds each input port.

    Systems are addressed with the chain of diagrams that holds them (root first). A nested
    diagram that is transparent is traced through its exported ports: its output to the inner
    system that makes it (`get_output_port_locator`), an inner system's exported input out to
    whatever feeds the diagram's port (`GetInputPortLocators`)."""

    def __init__(self, root: Diagram):
        self.root = root
        self._connections = {}  # id(diagram) -> {(id(reader), input): (writer, output)}
        self._exported = {}  # id(diagram) -> {(id(inner system), input): the diagram's input}

    def _maps(self, diagram):
        key = id(diagram)
        if key not in self._connections:
            self._connections[key] = {
                (id(reader), int(i)): (writer, int(o)) for (reader, i), (writer, o) in diagram.connection_map().items()
            }
            self._exported[key] = {
                (id(inner), int(i)): j
                for j in range(diagram.num_input_ports())
                for inner, i in diagram.GetInputPortLocators(InputPortIndex(j))
            }
        return self._connections[key], self._exported[key]

    def writer(self, chain: tuple, system, input_index: int):
        """(chain, writer, output index) of what feeds input `input_index` of `system`, or None
        where nothing does (an unconnected input, or an input the root diagram exports)."""
        connections, exported = self._maps(chain[-1])
        if (id(system), input_index) in connections:
            writer, output = connections[(id(system), input_index)]
            return self._inside(chain, writer, output)
        if (id(system), input_index) in exported and len(chain) > 1:
            return self.writer(chain[:-1], chain[-1], exported[(id(system), input_index)])
        return None

    @staticmethod
    def _inside(chain, writer, output):
        while isinstance(writer, Diagram) and role(writer) == "transparent":
            chain = chain + (writer,)
            writer, output = writer.get_output_port_locator(OutputPortIndex(output))
            output = int(output)
        return chain, writer, output

    @staticmethod
    def name(chain: tuple, system) -> str:
        """The system's name, with the nested diagrams below the root: 'relay/selector'."""
        return "/".join([d.get_name() for d in chain[1:]] + [system.get_name()])

    def systems(self, chain=None):
        """(chain, system) for every system of the diagram, nested ones included."""
        chain = chain or (self.root,)
        for system in chain[-1].GetSystems():
            yield chain, system
            if isinstance(system, Diagram):
                yield from self.systems(chain + (system,))


def _sources(wiring: Wiring, chain, system, input_index: int, path: list, visited: frozenset):
    """The traces that end at a forbidden or unclassified source, each a list of hops from the
    source's output port to the checked input."""
    found = wiring.writer(chain, system, input_index)
    if found is None:
        return
    chain, writer, output = found
    name = wiring.name(chain, writer)
    kind = role(writer)
    if kind == "forbidden":
        yield [f"{name}.{writer.get_output_port(output).get_name()}"] + path
    elif kind == "unclassified":
        yield [f"{name}.{writer.get_output_port(output).get_name()} (unclassified: {type(writer).__module__}.{type(writer).__name__})"] + path
    elif kind == "transparent" and id(writer) not in visited:
        n = writer.num_input_ports()
        for i in range(n):
            hop = name if n == 1 else f"{name}.{writer.get_input_port(i).get_name()}"
            yield from _sources(wiring, chain, writer, i, [hop] + path, visited | {id(writer)})


def input_leaks(diagram: Diagram) -> list:
    """Every path by which the plant, the SceneGraph or the truth reaches an input of a
    perception or control system, one line each: 'source.port -> hop -> ... -> system.input'.
    A hop is a Drake system in between, named with the input it is entered by where it has
    more than one."""
    wiring = Wiring(diagram)
    leaks = []
    for chain, system in wiring.systems():
        if not is_checked(system):
            continue
        for i in range(system.num_input_ports()):
            end = f"{wiring.name(chain, system)}.{system.get_input_port(i).get_name()}"
            for trace in _sources(wiring, chain, system, i, [end], frozenset()):
                line = " -> ".join(trace)
                if line not in leaks:
                    leaks.append(line)
    return leaks


# ---------------------------------------------------------------------------------------------
# Check 3: what perception and control systems hold from their constructors.

# Types no perception or control system may hold, and what they would tell it.
FORBIDDEN_HELD = {
    ObjectSpec: "an object's place, size and material",
    CustomMaterial: "an object's stiffness",
    Material: "an object's stiffness",
    PlacedObject: "an object's place, size and stiffness",
    ContactProbe: "an object's stiffness (the probe that defines it)",
    ContactTruth: "the ground truth of the contacts",
    Scenario: "the scenario, objects and all",
    ExtendedImpedanceSpec: "the wall's place and stiffness",
}
# How deep the walk goes from the system: system._model._plant is two levels.
HELD_DEPTH = 4


def _children(obj):
    """(label, value) of what a held value itself holds, where the walk goes on: plain
    containers, dataclasses and tactile_drake objects, partials and closures."""
    if isinstance(obj, dict):
        return [(f"[{k!r}]", v) for k, v in obj.items()]
    if isinstance(obj, (list, tuple, set, frozenset)):
        return [(f"[{i}]", v) for i, v in enumerate(obj)]
    if isinstance(obj, functools.partial):
        return [(".func", obj.func)] + [(f".args[{i}]", v) for i, v in enumerate(obj.args)] + [(f".keywords[{k!r}]", v) for k, v in obj.keywords.items()]
    if isinstance(obj, types.FunctionType):
        cells = zip(obj.__code__.co_freevars, obj.__closure__ or ())
        return [(f".<closure {n}>", c.cell_contents) for n, c in cells if c.cell_contents is not None] + [
            (f".<default {i}>", v) for i, v in enumerate(obj.__defaults__ or ())
        ]
    if isinstance(obj, types.MethodType):
        return [(".__self__", obj.__self__), (".__func__", obj.__func__)]
    if hasattr(obj, "__wrapped__") and callable(obj):  # functools.lru_cache and the like
        return [(".__wrapped__", obj.__wrapped__)]
    if dataclasses.is_dataclass(obj) or _in_package(obj, ("tactile_drake",)):
        attributes = dict(getattr(obj, "__dict__", {}))
        for slot in getattr(type(obj), "__slots__", ()):
            if hasattr(obj, slot):
                attributes[slot] = getattr(obj, slot)
        # pydrake's own bookkeeping (it holds the DiagramBuilder and the port callbacks).
        return [(f".{k}", v) for k, v in attributes.items() if not k.startswith("_pydrake_internal")]
    return []


def held_values(system, classify):
    """(path, value, classify(value)) of everything the system holds, HELD_DEPTH levels deep;
    the walk does not go into a value that `classify` gives a reason for (one line a leak)."""
    seen, kept = {id(system)}, []  # kept alive, so that no id is reused while walking
    stack = [(label, value, 1) for label, value in reversed(_children_of_system(system))]
    while stack:
        path, value, depth = stack.pop()
        if id(value) in seen or value is None:
            continue
        seen.add(id(value))
        kept.append(value)
        reason = classify(value)
        yield path, value, reason
        if depth < HELD_DEPTH and reason is None:
            stack.extend((path + label, child, depth + 1) for label, child in reversed(_children(value)))


def _children_of_system(system):
    children = [(f".{k}", v) for k, v in vars(system).items() if not k.startswith("_pydrake_internal")]
    if hasattr(system, "get_multibody_plant_for_control"):  # Drake's stock controllers
        children.append((".get_multibody_plant_for_control()", system.get_multibody_plant_for_control()))
    return children


def _world_plant_reason(plant, station) -> str | None:
    """Why a held plant is the world's (None for an arm-only model): it is the station's plant,
    it has collision geometry on its world body (where objects and walls are welded), or a body
    or model instance is named after one of the scenario's objects."""
    if is_plant(station.plant) and plant is station.plant:
        return "the world's own plant"
    if plant.geometry_source_is_registered() and plant.GetCollisionGeometriesForBody(plant.world_body()):
        return "a plant with geometry welded to its world body (the scene's objects)"
    objects = {placed.spec.name for placed in station.objects}
    names = {plant.get_body(BodyIndex(i)).name() for i in range(plant.num_bodies())}
    names |= {plant.GetModelInstanceName(ModelInstanceIndex(i)) for i in range(plant.num_model_instances())}
    if names & objects:
        return f"a plant with the scene's objects {sorted(names & objects)}"
    return None


def _a(name: str) -> str:
    return f"an {name}" if name[0] in "AEIOU" else f"a {name}"


def _held_leak(value, station) -> str | None:
    for kind, what in FORBIDDEN_HELD.items():
        if isinstance(value, kind):
            return f"{_a(kind.__name__)} ({what})"
    if is_plant(value):
        reason = _world_plant_reason(value, station)
        return f"a MultibodyPlant: {reason}" if reason else None
    if is_scene_graph(value):
        return "a SceneGraph (the world's geometry, the objects' among it)"
    if isinstance(value, (InputPort, OutputPort)) and role(value.get_system()) == "forbidden":
        return f"the port {value.get_system().get_name()}.{value.get_name()} (it could be evaluated directly)"
    return None


def held_truth(station) -> list:
    """Every forbidden thing a perception or control system holds, one line each:
    'system holds <what> at <attribute path>'."""
    wiring = Wiring(station.diagram)
    leaks = []
    for chain, system in wiring.systems():
        if not is_checked(system):
            continue
        for path, _, reason in held_values(system, lambda value: _held_leak(value, station)):
            if reason:
                leaks.append(f"{wiring.name(chain, system)} holds {reason} at {path}")
    return leaks


# ---------------------------------------------------------------------------------------------
# The diagrams checked: every task's shipped one, every example scenario, the
# minimum_impedance task's other controllers and the fault monitored tasks with a fault.

SCENARIOS_DIR = examples_dir() / "scenarios"
SHIPPED = sorted(shipped_scenarios())
OTHER_EXAMPLES = sorted({p.name for p in SCENARIOS_DIR.glob("*.yaml")} - {p.name for p in shipped_scenarios().values()})
FAULT_TASKS = ["press", "stiffness_probe", "tactile_avoidance"]

# Real leaks found in today's diagrams, (case id -> the leak): none. A case listed here is
# marked xfail with its leak named, until the library is fixed.
KNOWN_LEAKS: dict = {}


def _check(case: str, station) -> None:
    """All three checks on a built station; a case of KNOWN_LEAKS is an xfail naming its leak."""
    leaks = truth_leaks(station) + input_leaks(station.diagram) + held_truth(station)
    if case in KNOWN_LEAKS and leaks:
        pytest.xfail(f"known leak: {KNOWN_LEAKS[case]}")
    assert leaks == [], "\n".join(leaks)


def _checked_systems(station) -> list:
    return [system for _, system in Wiring(station.diagram).systems() if is_checked(system)]


@pytest.mark.parametrize("name", SHIPPED)
def test_truth_feeds_only_loggers(name):
    station = build_station(load_scenario(shipped_scenarios()[name]))
    assert any(isinstance(s, ContactTruth) for s in station.diagram.GetSystems())
    assert truth_leaks(station) == []


@pytest.mark.parametrize("name", SHIPPED)
def test_perception_and_control_read_only_sensors_in_shipped_diagrams(name):
    """Every input of every perception and control system of the task's shipped diagram comes
    from the sensors, the commands or other perception and control (traced through the Drake
    systems between), and none of them holds an object's spec, the truth or the world's plant."""
    station = build_station(load_scenario(shipped_scenarios()[name]))
    assert _checked_systems(station), "no perception or control system found: the check would be empty"
    _check(f"shipped:{name}", station)


@pytest.mark.parametrize("file_name", OTHER_EXAMPLES)
def test_perception_and_control_read_only_sensors_in_every_example(file_name):
    """The same over the other example scenarios (their options change the wiring: a
    calibration curve, a slide, the WAM's cases)."""
    station = build_station(load_scenario(SCENARIOS_DIR / file_name))
    _check(f"example:{file_name}", station)


@pytest.mark.parametrize("controller", ["joint_pd", "inverse_dynamics"])
def test_the_wam_s_other_controllers_read_only_the_encoders(controller):
    """The minimum_impedance task's other controllers: its joint PD and Drake's stock inverse
    dynamics controller (a nested diagram, checked as a controller; it holds a model plant of
    the arm alone, which is allowed)."""
    scenario = load_scenario(shipped_scenarios()["minimum_impedance"])
    scenario.spec.controller = controller
    station = build_station(scenario)
    assert _checked_systems(station)
    _check(f"minimum_impedance:{controller}", station)


@pytest.mark.parametrize("name", FAULT_TASKS)
def test_with_a_fault_perception_and_control_read_only_the_faulty_sensors(name):
    """With a sensor fault injected, the fault block sits between the sensors and everything
    that reads them: the trace stops there (it is hardware) and nothing reads round it."""
    from tactile_drake.core.scenario import FaultSpec

    scenario = load_scenario(shipped_scenarios()[name])
    scenario.faults = [FaultSpec(kind="stuck", joint=3, start_s=1.0)]
    _check(f"fault:{name}", build_station(scenario))


# ---------------------------------------------------------------------------------------------
# The checks can fail.


def _press_pieces():
    """The press station's plant with its springs, drives and sensors, built by the library's
    own functions, for a test to wire its own perception and control to."""
    from tactile_drake.core.station import add_elastic_arm_plant

    scenario = load_scenario(shipped_scenarios()["press"])
    builder = DiagramBuilder()
    return scenario, builder, add_elastic_arm_plant(builder, scenario)


def _press_controller(scenario, parts):
    """The press controller as build_press makes it."""
    from tactile_drake.core.station import set_resting_start
    from tactile_drake.tasks.press import press_controller

    link_start = np.radians(scenario.spec.start_angles_deg)
    return press_controller(scenario, parts, link_start, set_resting_start(parts, link_start))


def test_a_controller_wired_to_the_truth_is_caught():
    """The check can fail: a diagram whose truth feeds a controller is reported."""
    from pydrake.systems.primitives import Gain

    from tactile_drake.core.station import add_observers, finish

    scenario, builder, parts = _press_pieces()
    observers = add_observers(builder, scenario, parts)
    sneaky = builder.AddNamedSystem("sneaky_controller", Gain(1.0, size=TRUTH.size))
    builder.Connect(parts.truth.GetOutputPort("truth"), sneaky.get_input_port())
    builder.Connect(parts.encoders.GetOutputPort("motor_angles_rad"), parts.drive.GetInputPort("motor_torque_command_nm"))
    station = finish(builder, scenario, parts, observers, {}, None)
    assert truth_leaks(station) == ["contact_truth.truth -> sneaky_controller.u0"]


def test_the_true_external_torque_into_an_observer_is_caught():
    """The trace can fail: the plant's generalized contact forces (the true external torque),
    through a Drake gain that picks the link joints, into the momentum observer's torque input
    are reported with their path; the first check alone does not see them."""
    from pydrake.systems.primitives import MatrixGain

    from tactile_drake.core.station import finish
    from tactile_drake.perception.gravity_observer import GravityObserver
    from tactile_drake.perception.momentum_observer import MomentumObserver

    scenario, builder, parts = _press_pieces()
    plant, arm, readings, period = parts.plant, parts.arm, parts.readings, scenario.sensor.period_s
    contact_forces = plant.get_generalized_contact_forces_output_port(arm.model_instance)
    pick = np.zeros((arm.num_joints, contact_forces.size()))
    pick[np.arange(arm.num_joints), arm.link_v] = 1.0
    gain = builder.AddNamedSystem("gain", MatrixGain(pick))
    builder.Connect(contact_forces, gain.get_input_port())
    gravity = builder.AddNamedSystem("gravity_observer", GravityObserver(parts.model, period_s=period))
    momentum = builder.AddNamedSystem("momentum_observer", MomentumObserver(parts.model, period_s=period))
    for observer in (gravity, momentum):
        builder.Connect(readings.motor_angles_rad, observer.GetInputPort("motor_angles_rad"))
    builder.Connect(readings.measured_torque_nm, gravity.GetInputPort("measured_torque_nm"))
    builder.Connect(gain.get_output_port(), momentum.GetInputPort("measured_torque_nm"))
    station = finish(builder, scenario, parts, (gravity, momentum), {}, None)

    assert truth_leaks(station) == []
    assert input_leaks(station.diagram) == ["plant.tsetserukou_generalized_contact_forces -> gain -> momentum_observer.measured_torque_nm"]


def test_the_plant_state_and_the_truth_into_a_controller_are_caught():
    """The trace can fail through nested diagrams and many-input systems: the plant's state,
    through a selector inside a nested diagram and an adder whose other input is the encoders'
    (legitimate, not reported), into the press controller's velocity input; and the truth,
    through a gain, into its external torque input. Each is one line with its path."""
    from pydrake.systems.primitives import Adder, MatrixGain

    from tactile_drake.core.station import add_fault_monitor, add_observers, finish

    scenario, builder, parts = _press_pieces()
    plant, arm, readings = parts.plant, parts.arm, parts.readings
    gravity, momentum = add_observers(builder, scenario, parts)
    controller = builder.AddNamedSystem("press_controller", _press_controller(scenario, parts))

    state = plant.get_state_output_port(arm.model_instance)
    pick = np.zeros((arm.num_joints, state.size()))
    pick[np.arange(arm.num_joints), plant.num_positions(arm.model_instance) + arm.motor_v] = 1.0
    inner = DiagramBuilder()
    selector = inner.AddNamedSystem("selector", MatrixGain(pick))
    inner.ExportInput(selector.get_input_port(), "state")
    inner.ExportOutput(selector.get_output_port(), "motor_velocities")
    relay = builder.AddNamedSystem("relay", inner.Build())
    builder.Connect(state, relay.get_input_port(0))
    velocity_sum = builder.AddNamedSystem("velocity_sum", Adder(2, arm.num_joints))
    builder.Connect(readings.motor_velocities_rad_per_s, velocity_sum.get_input_port(0))
    builder.Connect(relay.get_output_port(0), velocity_sum.get_input_port(1))
    builder.Connect(velocity_sum.get_output_port(), controller.GetInputPort("motor_velocities_rad_per_s"))

    to_torque = builder.AddNamedSystem("truth_gain", MatrixGain(np.zeros((arm.num_joints, TRUTH.size))))
    builder.Connect(parts.truth.GetOutputPort("truth"), to_torque.get_input_port())
    builder.Connect(to_torque.get_output_port(), controller.GetInputPort("external_torque_nm"))

    builder.Connect(readings.motor_angles_rad, controller.GetInputPort("motor_angles_rad"))
    builder.Connect(gravity.GetOutputPort("model_gravity_torque_nm"), controller.GetInputPort("model_gravity_torque_nm"))
    command = controller.GetOutputPort("motor_torque_command_nm")
    builder.Connect(command, parts.drive.GetInputPort("motor_torque_command_nm"))
    monitor = add_fault_monitor(builder, scenario, parts, command)
    builder.Connect(monitor.GetOutputPort("fault"), controller.GetInputPort("fault"))
    station = finish(builder, scenario, parts, (gravity, momentum), {}, None)

    assert sorted(input_leaks(station.diagram)) == [
        "contact_truth.truth -> truth_gain -> press_controller.external_torque_nm",
        "plant.tsetserukou_state -> relay/selector -> velocity_sum.u1 -> press_controller.motor_velocities_rad_per_s",
    ]


def test_a_system_given_an_object_or_the_world_s_plant_is_caught():
    """The constructor check can fail: a probe controller whose reference is aimed with the
    object's spec (held in a partial), and a momentum observer whose arm model evaluates a
    plant of the world, objects and all (a second one, built like the station's), are reported
    with where they hold it; the station's own arm models (arm-only plants) are not."""
    from tactile_drake.control.probe_controller import ProbeController, constant_velocity_reference
    from tactile_drake.core.station import add_elastic_plant, add_observers, finish
    from tactile_drake.perception.momentum_observer import MomentumObserver

    scenario, builder, parts = _press_pieces()
    arm, period = parts.arm, scenario.sensor.period_s
    observers = add_observers(builder, scenario, parts)
    assert held_truth(finish(builder, scenario, parts, observers, {}, None)) == []

    scenario, builder, parts = _press_pieces()
    observers = add_observers(builder, scenario, parts)
    aimed = functools.partial(
        lambda time_s, target, **kwargs: constant_velocity_reference(time_s, **kwargs),
        target=scenario.objects[0],
        start_rad=np.zeros(arm.num_joints),
        velocity_rad_per_s=np.zeros(arm.num_joints),
        ramp_s=0.5,
    )
    builder.AddNamedSystem(
        "probe_controller",
        ProbeController(arm, np.zeros(arm.num_joints), np.zeros(arm.num_joints), np.zeros(arm.num_joints), np.ones(arm.num_joints), reference=aimed),
    )
    world_builder = DiagramBuilder()  # kept alive: it owns the second world plant
    world_plant, _, _, _ = add_elastic_plant(world_builder, scenario)
    world_model = copy.copy(parts.model)
    world_model._plant = world_plant
    builder.AddNamedSystem("world_model_observer", MomentumObserver(world_model, period_s=period))
    station = finish(builder, scenario, parts, observers, {}, None)

    assert held_truth(station) == [
        "probe_controller holds an ObjectSpec (an object's place, size and material) at ._reference.keywords['target']",
        "world_model_observer holds a MultibodyPlant: a plant with geometry welded to its world body (the scene's objects) at ._model._plant",
    ]


# ---------------------------------------------------------------------------------------------


def writers_to(diagram, system) -> dict:
    """Input port name of `system` -> the system that feeds it."""
    return {system.get_input_port(int(index)).get_name(): writer for (reader, index), (writer, _) in diagram.connection_map().items() if reader is system}


@pytest.mark.parametrize("name", FAULT_TASKS)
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
    assert {w.get_name() for w in writers_to(station.diagram, faults).values()} == {"torque_sensor", "encoders"}
    assert truth_leaks(station) == []
