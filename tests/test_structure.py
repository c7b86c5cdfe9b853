"""The package's shape: its layers (the table LAYERS) and no import against them, the task and
arm registries, no import cycle, no reach into another module's private names, no per-task
branch in the runner, no module over 400 lines; and the one convention for signals: a vector's
fields named by its producer's SignalLayout (no index dictionaries), every output port of our
systems declaring what its value depends on."""

import ast
import pkgutil
from pathlib import Path

import pytest

import tactile_drake
import tactile_drake.tasks
from tactile_drake.arms import ARMS, arm_description
from tactile_drake.base.signal_layout import SignalLayout
from tactile_drake.core.scenario import ScenarioError
from tactile_drake.runs.diagrams import build_station, shipped_scenarios
from tactile_drake.tasks import TASK_NAMES, all_tasks, task
from tactile_drake.tasks.scenario_file import load_scenario, load_scenario_text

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
    """tasks/ holds a module per task, each task's helpers named for it (`<task>_spec.py`,
    `tactile_avoidance_plots.py`), and the scenario file's reader."""
    modules = {m.name for m in pkgutil.iter_modules(tactile_drake.tasks.__path__)}
    assert set(TASK_NAMES) <= modules
    helpers = modules - set(TASK_NAMES) - {"scenario_file"}
    assert all(any(m.startswith(name + "_") for name in TASK_NAMES) for m in helpers), sorted(helpers)
    for name in TASK_NAMES:
        found = task(name)
        assert found.name == name and found.arms
        assert all(arm in ARMS for arm in found.arms)
        assert f"{name}_spec" in modules and found.spec_type.__module__ == f"tactile_drake.tasks.{name}_spec"
    sections = [t.section for t in all_tasks()]
    assert len(set(sections)) == len(sections)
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


def test_a_scenario_holds_its_own_tasks_section_only():
    """A probe scenario with a press section is refused, naming both (not held to the press
    section's rules, nor silently ignoring it)."""
    with pytest.raises(ScenarioError, match=r"^press: the press task's section, in a scenario of the stiffness_probe task"):
        load_scenario_text("task: stiffness_probe\npress: {start_angles_deg: [0]}")
    assert load_scenario_text("task: stiffness_probe").task == "stiffness_probe"


def test_no_module_is_over_400_lines():
    long = {str(p.relative_to(PACKAGE)): n for p in PACKAGE.rglob("*.py") if (n := len(p.read_text().splitlines())) > 400}
    assert long == {}


def index_dictionaries(source: str) -> list:
    """Module-level names bound to a dict literal of two or more entries whose values are all
    integers or slice(...) calls: a signal's layout written by hand."""
    found = []
    for node in ast.parse(source).body:
        if isinstance(node, ast.Assign) and isinstance(node.value, ast.Dict) and len(node.value.values) >= 2:
            values = node.value.values
            ints = [v.value for v in values if isinstance(v, ast.Constant) and type(v.value) is int]
            slices = [v for v in values if isinstance(v, ast.Call) and getattr(v.func, "id", None) == "slice"]
            # Indices: all entries ints or slices, the ints distinct from 0 (not a table of sizes).
            if len(ints) + len(slices) == len(values) and (slices or (len(set(ints)) == len(ints) and min(ints) == 0)):
                found.extend(t.id for t in node.targets if isinstance(t, ast.Name))
    return found


def test_signals_are_laid_out_by_their_producers_signal_layout():
    """No module writes a vector's indices as a dictionary; the check finds one that does."""
    found = {str(p.relative_to(PACKAGE)): names for p in PACKAGE.rglob("*.py") if (names := index_dictionaries(p.read_text()))}
    assert found == {}
    source = 'POINT = {"time_s": 0, "position_m": slice(1, 4)}\nFLAGS = {"a": 0, "b": 1}\nLIMITS = {"a": 1.5, "b": 2}\nSIZES = {"box": 3, "table": 3}'
    assert index_dictionaries(source) == ["POINT", "FLAGS"]


def test_a_signal_layout_indexes_its_fields_in_order():
    layout = SignalLayout("time_s", ("position_m", 3), "force_n")
    assert layout.size == 5 and list(layout) == ["time_s", "position_m", "force_n"]
    assert layout["position_m"] == slice(1, 4) and layout["force_n"] == 4
    assert layout.pack(force_n=2.0, position_m=[1.0, 2.0, 3.0]).tolist() == [0.0, 1.0, 2.0, 3.0, 2.0]
    with pytest.raises(KeyError, match="the fields are time_s, position_m, force_n"):
        layout["speed"]
    with pytest.raises(ValueError, match="named twice"):
        SignalLayout("a", ("a", 2))


def ports_without_prerequisites(diagram) -> list:
    """'system.port' of every output port of our LeafSystems (a tactile_drake class) in `diagram`
    whose value is declared to depend on everything (Drake's default, all_sources)."""
    found = []
    for system in diagram.GetSystems():
        if not type(system).__module__.startswith("tactile_drake."):
            continue
        for i in range(system.num_output_ports()):
            port = system.get_output_port(i)
            if hasattr(port, "cache_entry") and port.cache_entry().has_default_prerequisites():
                found.append(f"{system.get_name()}.{port.get_name()}")
    return found


@pytest.mark.parametrize("name", sorted(shipped_scenarios()))
def test_every_output_port_declares_its_prerequisites(name):
    """Each output of our systems names what it is computed from (`prerequisites_of_calc`): its
    state, or the inputs it reads; so that Drake neither recomputes it for an unrelated change
    nor, for a state output, sees a false loop through a feedthrough."""
    assert ports_without_prerequisites(build_station(load_scenario(shipped_scenarios()[name])).diagram) == []


def test_a_port_without_prerequisites_is_found():
    from pydrake.systems.framework import DiagramBuilder, LeafSystem

    class Bare(LeafSystem):
        __module__ = "tactile_drake.tests_only"

        def __init__(self):
            super().__init__()
            self.DeclareVectorOutputPort("y", 1, lambda context, output: output.SetAtIndex(0, 1.0))
            self.DeclareVectorOutputPort("z", 1, lambda context, output: output.SetAtIndex(0, 1.0), prerequisites_of_calc={self.nothing_ticket()})

    builder = DiagramBuilder()
    builder.AddNamedSystem("bare", Bare())
    assert ports_without_prerequisites(builder.Build()) == ["bare.y"]
