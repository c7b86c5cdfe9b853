"""A scenario's diagram (built by its task), and the Graphviz export of every shipped diagram."""

import re
import subprocess
from pathlib import Path

from pydrake.systems.framework import Diagram

from tactile_drake.base.paths import examples_dir
from tactile_drake.core.scenario import Scenario
from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.core.station import Station
from tactile_drake.tasks import all_tasks
from tactile_drake.tasks import task as find_task


def build_station(scenario: Scenario, meshcat=None, **options) -> Station:
    """The scenario's diagram, built by its task; `options` go to the task's builder."""
    return find_task(scenario.task).build(scenario, meshcat, **options)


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
    """task name -> the path of the scenario whose diagram diagrams/ ships, for every task."""
    return {task.name: examples_dir() / "scenarios" / task.shipped_scenario for task in all_tasks()}


def write_diagrams(out_dir: Path) -> list:
    """Writes `<name>.dot` and `<name>.svg` (when Graphviz's `dot` is there) for every shipped
    diagram; returns the paths written."""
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
