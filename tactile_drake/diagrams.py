"""The task builders by name (scenario -> Diagram), and the Graphviz export of every shipped
diagram."""

import re
import subprocess
from pathlib import Path

from pydrake.systems.framework import Diagram

from tactile_drake.avoidance_diagram import build_tactile_avoidance
from tactile_drake.press_diagram import build_press
from tactile_drake.probe_diagram import build_stiffness_probe
from tactile_drake.scenario import Scenario
from tactile_drake.station import Station

BUILDERS = {"press": build_press, "stiffness_probe": build_stiffness_probe, "tactile_avoidance": build_tactile_avoidance}


def build_station(scenario: Scenario, meshcat=None, **options) -> Station:
    """The task's diagram; `options` go to its builder."""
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
