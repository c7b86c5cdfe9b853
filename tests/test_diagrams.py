"""The committed Graphviz pictures are those of the diagrams the code builds today."""

import pytest

from tactile_drake.base.paths import models_dir
from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.runs.diagrams import build_station, graphviz_string, shipped_scenarios

DIAGRAMS = models_dir().parent / "diagrams"


@pytest.mark.parametrize("name, scenario", sorted(shipped_scenarios().items()))
def test_committed_dot_is_current(name, scenario):
    committed = DIAGRAMS / f"{name}.dot"
    assert committed.is_file(), f"diagrams/{name}.dot is missing: run `tactile-drake diagrams`"
    current = graphviz_string(build_station(load_scenario(scenario)).diagram)
    assert committed.read_text() == current, f"diagrams/{name}.dot is stale: run `tactile-drake diagrams`"
    assert (DIAGRAMS / f"{name}.svg").is_file()
