"""A piece of the arm's hardware made of Drake's C++ systems, as one Diagram."""

from pydrake.systems.framework import Diagram, DiagramBuilder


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

