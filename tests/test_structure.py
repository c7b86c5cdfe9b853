"""The package's shape: the task and arm registries, no import cycle, no reach into another
module's private names, and no per-task branch in the runner."""

import ast
import pkgutil
from pathlib import Path

import pytest

import tactile_drake
import tactile_drake.tasks
from tactile_drake.arms import ARMS, arm_description
from tactile_drake.core.scenario import ScenarioError, load_scenario_text
from tactile_drake.tasks import TASK_NAMES, task

PACKAGE = Path(tactile_drake.__file__).parent


def module_imports() -> dict:
    """module name -> the tactile_drake modules it imports at module level or in functions, and
    the private names it takes from them ({module: [(imported module, name), ...]})."""
    graph, private = {}, {}
    for path in PACKAGE.rglob("*.py"):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        graph[name], private[name] = set(), []
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("tactile_drake"):
                graph[name].add(node.module)
                private[name] += [(node.module, a.name) for a in node.names if a.name.startswith("_")]
            elif isinstance(node, ast.Import):
                graph[name] |= {a.name for a in node.names if a.name.startswith("tactile_drake")}
    return graph, private


def find_cycle(graph: dict):
    """One import cycle as a list of modules, or None. A package's import of its own submodules
    (its __init__ registering them) is not an edge back."""
    state = {}

    def visit(node, stack):
        state[node] = "open"
        for other in sorted(graph.get(node, ())):
            if node.startswith(other + "."):
                continue  # a submodule importing its package's __init__
            if state.get(other) == "open":
                return stack[stack.index(other) :] + [other]
            if other not in state:
                found = visit(other, stack + [other])
                if found:
                    return found
        state[node] = "done"
        return None

    for start in sorted(graph):
        if start not in state:
            found = visit(start, [start])
            if found:
                return found
    return None


def test_find_cycle_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_no_import_cycle():
    graph, _ = module_imports()
    assert find_cycle(graph) is None


def test_no_module_imports_private_names():
    _, private = module_imports()
    assert {m: names for m, names in private.items() if names} == {}


def test_every_task_module_is_registered_under_its_name():
    modules = {m.name for m in pkgutil.iter_modules(tactile_drake.tasks.__path__)}
    assert modules == set(TASK_NAMES)
    for name in TASK_NAMES:
        found = task(name)
        assert found.name == name and found.arms
        assert all(arm in ARMS for arm in found.arms)
    with pytest.raises(ValueError, match="available: press"):
        task("juggling")


def test_runner_has_no_per_task_branch():
    """runs/runner.py names no task: no task's name as a string, no task module imported."""
    tree = ast.parse((PACKAGE / "runs" / "runner.py").read_text())
    strings = {node.value for node in ast.walk(tree) if isinstance(node, ast.Constant) and isinstance(node.value, str)}
    assert strings.isdisjoint(TASK_NAMES)
    modules = {node.module for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    assert not any(m.startswith("tactile_drake.tasks.") for m in modules)


def test_arm_description():
    arm = arm_description("tsetserukou")
    assert arm.num_joints == 4 and arm.elastic is not None
    assert arm.joint_labels[arm.pressing_joint] == "joint 4 (elbow)"
    with pytest.raises(ValueError, match="available: tsetserukou"):
        arm_description("wam3000")


def test_per_joint_lists_are_checked_against_the_arms_joint_count():
    with pytest.raises(ScenarioError, match=r"press.start_angles_deg: expected 4 numbers"):
        load_scenario_text("press: {start_angles_deg: [0, 0, 100]}")
    with pytest.raises(ScenarioError, match=r"^arm: unknown arm 'wam3000'"):
        load_scenario_text("arm: wam3000")


def test_only_the_tasks_own_section_is_checked():
    """A probe scenario is not held to the press section's rules."""
    scenario = load_scenario_text("task: stiffness_probe\npress: {start_angles_deg: [0]}")
    assert scenario.task == "stiffness_probe"
