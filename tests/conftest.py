"""Shared fixtures: one demo run per session, reused by the tests that look at its outputs."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PRESS_SCENARIO = ROOT / "examples" / "scenarios" / "press_sponge.yaml"


@pytest.fixture(scope="session")
def press_run(tmp_path_factory):
    """The demo scenario run once, with its Meshcat recording saved as HTML."""
    from pydrake.geometry import Meshcat, MeshcatParams

    from tactile_drake.runner import run
    from tactile_drake.scenario import load_scenario

    out = tmp_path_factory.mktemp("press")
    meshcat = Meshcat(MeshcatParams(host="localhost"))
    result = run(load_scenario(PRESS_SCENARIO), out, meshcat=meshcat, html_path=out / "press.html", progress=False)
    return out, result


def full_tier_except(values, *default) -> list:
    """Parameters of a test: those in `default` run in the default tier, the others only in the
    full tier (marker `full`, `scripts/test --full`). A tuple value is one set of arguments."""

    def param(value, *marks):
        return pytest.param(*value, marks=marks) if isinstance(value, tuple) else pytest.param(value, marks=marks)

    return [param(v) if v in default else param(v, pytest.mark.full) for v in values]
