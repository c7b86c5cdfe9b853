"""Property-based (hypothesis): the shipped scenarios, mutated (keys dropped, values retyped,
numbers perturbed to negative, zero, huge, NaN or infinite, keys inserted, or replaced by random
bytes), load as a valid Scenario or fail with ScenarioError, never with another exception. The
full tier runs 200 examples; the default tier 25."""

import copy
import math

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tactile_drake.core.scenario import ScenarioError
from tactile_drake.tasks.scenario_file import load_scenario_text

from conftest import ROOT

SHIPPED = {path.name: yaml.safe_load(path.read_text()) for path in sorted((ROOT / "examples" / "scenarios").glob("*.yaml"))}
ODD_VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, -1, 0.0, -0.5, 1e300, math.nan, math.inf, -math.inf, "", "wood", "!!", [], {}, [1], {"a": 1}]),
    st.text(max_size=12), st.lists(st.floats(-5, 5), max_size=5),
)


def _paths(node, prefix=()):
    """Every (path, value) in a YAML tree; a path is a tuple of keys and list indices."""
    yield prefix, node
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _paths(value, prefix + (key,))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _paths(value, prefix + (i,))


def _parent(tree, path):
    for key in path[:-1]:
        tree = tree[key]
    return tree


@st.composite
def mutated(draw):
    name = draw(st.sampled_from(sorted(SHIPPED)))
    tree = copy.deepcopy(SHIPPED[name])
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p, _ in _paths(tree) if p]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = _parent(tree, path)
        action = draw(st.sampled_from(["drop", "retype", "perturb", "insert"]))
        if action == "drop":
            del parent[path[-1]]
        elif action == "retype":
            parent[path[-1]] = draw(ODD_VALUES)
        elif action == "perturb" and isinstance(parent[path[-1]], (int, float)) and not isinstance(parent[path[-1]], bool):
            parent[path[-1]] = parent[path[-1]] * draw(st.sampled_from([-1.0, 0.0, 1e-9, 1e9, math.nan, math.inf]))
        elif isinstance(parent, dict):
            parent[draw(st.text(min_size=1, max_size=8))] = draw(ODD_VALUES)
    return yaml.safe_dump(tree, allow_unicode=True)


def _loads_or_says_why(text):
    try:
        load_scenario_text(text, "fuzzed.yaml")
    except ScenarioError as error:
        message = str(error)
        assert message and "\n" not in message and "Traceback" not in message


def _check(examples):
    @settings(max_examples=examples, deadline=None, suppress_health_check=[HealthCheck.too_slow])
    @given(st.one_of(mutated(), st.binary(max_size=200).map(lambda b: b.decode("utf-8", "replace"))))
    def check(text):
        _loads_or_says_why(text)

    check()


def test_mutated_scenarios_load_or_fail_with_scenario_error():
    _check(25)


@pytest.mark.full
def test_mutated_scenarios_load_or_fail_with_scenario_error_200():
    _check(200)
