"""A piece of the arm's hardware made of Drake's C++ systems, as one Diagram."""

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Demultiplexer


class HardwareDiagram(Diagram):
    """A Diagram of Drake's C++ systems that stands for one piece of the arm's hardware (the
    torque sensors, the motor drives), built by `hardware_diagram`. It is a class of its own only
    so that what it is can be told from its package, as for the hardware's LeafSystems: a trace
    of what perception and control read stops at the hardware (which may read the plant: it is
    what measures it) instead of going on through its gains to the plant's state. It adds no
    Python to a tick: Drake evaluates its systems in C++."""


def hardware_diagram(builder: DiagramBuilder, name: str) -> HardwareDiagram:
    """The systems of `builder` (its ports exported) built into a HardwareDiagram named `name`."""
    diagram = HardwareDiagram()
    builder.BuildInto(diagram)
    diagram.set_name(name)
    return diagram



def symbolic_hardware(system, system_name: str, input_name: str, outputs: dict, name: str) -> HardwareDiagram:
    """One SymbolicVectorSystem (or any system of one input and one output port) as a
    HardwareDiagram named `name`: its input exported as `input_name`, its output split into the
    named ports of `outputs` (name -> size, in the output's order)."""
    builder = DiagramBuilder()
    inner = builder.AddNamedSystem(system_name, system)
    parts = builder.AddNamedSystem("outputs", Demultiplexer(list(outputs.values())))
    builder.Connect(inner.get_output_port(), parts.get_input_port())
    builder.ExportInput(inner.get_input_port(), input_name)
    for index, port in enumerate(outputs):
        builder.ExportOutput(parts.get_output_port(index), port)
    return hardware_diagram(builder, name)
