"""Shared fixtures: one demo run per session, reused by the tests that look at its outputs; the
test tiers' helpers; and an optional time budget for a run."""

import os
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PRESS_SCENARIO = ROOT / "examples" / "scenarios" / "press_sponge.yaml"


@pytest.fixture(scope="session")
def press_run(tmp_path_factory):
    """The demo scenario run once, with its Meshcat recording saved as HTML."""
    from pydrake.geometry import Meshcat, MeshcatParams

    from tactile_drake.tasks.scenario_file import load_scenario
    from tactile_drake.runs.runner import run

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


# TACTILE_DRAKE_TIME_BUDGET_S (seconds, unset or 0 for none): a test that would start after the
# budget is spent is skipped, saying so. CI sets it for the full tier, so that a slow machine ends
# the run in time with what it could do, rather than not at all.
TIME_BUDGET_S = float(os.environ.get("TACTILE_DRAKE_TIME_BUDGET_S") or 0.0)
_START_S = time.monotonic()

# The full tier's cheaper and more distinct tests first, so that a budget cuts the repetitions:
# the probe's cases, then one avoidance per material and scene, then the moved and resized ones.
_ORDER = ("test_stiffness_probe.py", "test_reach_into_a_box", "test_table_top", "test_first_contact_on_the_upper_arm", "test_round_obstacle", "test_box_vertex", "test_moved_and_resized_obstacle")


def _rank(item) -> int:
    return next((i for i, key in enumerate(_ORDER) if key in item.nodeid), -1)


def pytest_collection_modifyitems(config, items):
    items.sort(key=_rank)  # stable: the order within each group is the files' own


def pytest_runtest_setup(item):
    spent = time.monotonic() - _START_S
    if TIME_BUDGET_S and spent > TIME_BUDGET_S:
        pytest.skip(f"not started: the time budget of {TIME_BUDGET_S:.0f} s (TACTILE_DRAKE_TIME_BUDGET_S) was spent")
