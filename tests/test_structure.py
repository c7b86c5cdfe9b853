"""The package's shape: its layers (the table LAYERS) and no import against them, the task and
arm registries, no import cycle, no reach into another module's private names, and no per-task
branch in the runner."""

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

# The layers of tactile_drake, from the ground up, each the packages (or top-level modules) it
# holds. A module may import its own package and the packages of lower layers; two packages of
# one layer stand side by side and import neither each other nor anything above. The data flow:
# the plant's world and arms, what a real arm's hardware reads of them, perception, control (and,
# beside it, the core that builds a station and runs it), then what is built of those.
LAYERS = (
    ("base",),  # helpers every layer may use
    ("world", "arms"),  # the objects, materials and truth; the arm registry
    ("hardware",),  # sensors, encoders, drives, stiction, injected faults
    ("perception",),  # observers, contact estimation and localisation, fault detection
    ("control", "core"),  # the controllers; the scenario, stations, simulation and scores
    ("identification",),  # seed 001's identification of the WAM
    ("tasks",),  # one module per task, and the registry
    ("runs",),  # one run, every task's diagram, seed 001's study: through the registry
    ("sweeps",),  # many runs from a sweep file
    ("bench",),  # what the tasks, the observers and a sweep cost
    ("cli", "__main__"),  # the `tactile-drake` command (and `python -m tactile_drake`, if ever)
)
# What tactile_drake/ may hold beside the layers' packages: its own face and the command line.
TOP_LEVEL_FILES = {"__init__.py", "cli.py", "__main__.py"}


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


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def resolved_imports() -> dict:
    """module name -> the tactile_drake modules it imports (at module level or in functions), read
    with `ast`: `from tactile_drake.x import y` is the module `tactile_drake.x.y` where y is one,
    else `tactile_drake.x`; a relative import is resolved against the importing module."""
    paths = {module_name(path): path for path in PACKAGE.rglob("*.py")}

    def module_of(name: str) -> str:
        while name not in paths:
            name = name.rpartition(".")[0]
        return name

    graph = {}
    for name, path in paths.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        graph[name] = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                graph[name] |= {module_of(a.name) for a in node.names if a.name.split(".")[0] == "tactile_drake"}
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(anchor + ([base] if base else []))
                if base.split(".")[0] == "tactile_drake":
                    graph[name] |= {module_of(f"{base}.{a.name}") if f"{base}.{a.name}" in paths else module_of(base) for a in node.names}
    return graph


def layer_of(module: str) -> tuple:
    """(layer index, package) of a tactile_drake module; the package's own __init__ (it holds
    only the version) is on the ground."""
    parts = module.split(".")
    if len(parts) == 1:
        return 0, ""
    package = parts[1]
    for index, packages in enumerate(LAYERS):
        if package in packages:
            return index, package
    raise AssertionError(f"{module}: its package {package!r} is in no layer of LAYERS")


def upward_imports(graph: dict) -> list:
    """Every import that goes to a higher layer, or to another package of the same layer, as
    'importer -> imported' strings."""
    found = []
    for importer, imported in sorted(graph.items()):
        layer, package = layer_of(importer)
        for other in sorted(imported):
            other_layer, other_package = layer_of(other)
            if other_layer > layer or (other_layer == layer and other_package not in (package, "")):
                found.append(f"{importer} -> {other}")
    return found


def test_the_package_holds_only_its_layers_packages():
    """tactile_drake/ holds packages, each in LAYERS, and beside them its face and the command
    line only."""
    entries = {p.name for p in PACKAGE.iterdir() if p.name != "__pycache__"}
    packages = {name for name in entries if (PACKAGE / name / "__init__.py").is_file()}
    assert entries - packages <= TOP_LEVEL_FILES, f"not in a package: {sorted(entries - packages - TOP_LEVEL_FILES)}"
    layered = {name for layer in LAYERS for name in layer}
    assert packages <= layered, f"packages in no layer: {sorted(packages - layered)}"
    assert layered - packages <= {"cli", "__main__"}, f"layers name what is not there: {sorted(layered - packages)}"


def test_no_import_runs_up_the_layers():
    assert upward_imports(resolved_imports()) == []


def test_upward_imports_are_caught():
    """The checks can fail: an import from perception up to control, one between two packages
    of a layer and a module in no layer are reported; an import is read as the module it names."""
    graph = {"tactile_drake.perception.a": {"tactile_drake.control.b", "tactile_drake.perception.c", "tactile_drake.base.d"},
             "tactile_drake.core.e": {"tactile_drake.control.f", "tactile_drake"}}
    assert upward_imports(graph) == ["tactile_drake.core.e -> tactile_drake.control.f", "tactile_drake.perception.a -> tactile_drake.control.b"]
    with pytest.raises(AssertionError, match="in no layer"):
        layer_of("tactile_drake.systems.g")
    assert "tactile_drake.arms.elastic" in resolved_imports()["tactile_drake.perception.arm_model"]


def test_find_cycle_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_no_import_cycle():
    """No cycle among the modules, their imports read as `resolved_imports` does."""
    assert find_cycle(resolved_imports()) is None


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
