"""The sweep file (`tactile-drake sweep SWEEP.yaml`): a base scenario and the fields to vary, and
its expansion into runs.

```yaml
base: ../scenarios/stiffness_probe_wood.yaml   # a scenario file (relative to this file) or a mapping
set:                                           # the same for every run (optional)
  probe.arm_stiffness_scale: 1.0
grid:                                          # the cartesian product of these lists (optional)
  objects.0.material: [sponge, wood]
points:                                        # explicit points, each a mapping of fields (optional)
  - {seed: 0, duration_s: 8.0}
random:                                        # seeded draws (optional)
  count: 50
  seed: 7
  fields:
    objects.0.material.stiffness_n_per_m: {log_uniform: [300, 9000]}
    objects.0.position_m: {segment: [[0.17, 0, -0.36], [0.29, 0, -0.43]]}
    seed: {integers: [0, 999]}
success:                                       # what counts as a success, for the report (optional)
  target_reached: {equals: true}
  max_contact_force_n: {below: 10.0}
```

A field is a dotted key path into the scenario's YAML: mapping keys, and list indices as numbers
(`objects.0.size_m.2`). The runs are the product of the random draws, the grid and the points (an
absent section counts as one empty point), the draws outermost and the points innermost: a sweep
cut short has covered every grid point and point for the draws it reached. Within a run the
sections apply in the order set, grid, points, random, so that a later one may set part of a
list an earlier one gave. Random draws come from one
`numpy.random.default_rng(seed)`, draw after draw and field after field in the file's order, so
the same file gives the same runs.

A run's id is its index and a short hash of its whole scenario (`0007-3fa2b9c1`): a rerun of the
same sweep finds the runs it has already done; a changed base scenario gives new ids.

Success criteria name a summary key, or a figure `sweep_table.derived_figures` computes from the
summary (stiffness_relative_error_abs, classification_correct); the report counts the runs that
pass them all.
"""

import copy
import dataclasses
import hashlib
import itertools
import json
import math
import operator
import typing
from pathlib import Path

import numpy as np
import yaml

from tactile_drake.core.scenario import Scenario, ScenarioError
from tactile_drake.tasks.scenario_file import load_scenario_text

SECTIONS = ("base", "set", "grid", "points", "random", "success")
DRAW_KINDS = ("uniform", "log_uniform", "integers", "choice", "segment")
# A success criterion's test of a figure against its value.
CRITERIA = {"equals": operator.eq, "below": operator.lt, "above": operator.gt, "at_most": operator.le, "at_least": operator.ge}


@dataclasses.dataclass(frozen=True)
class Draw:
    """One random field: uniform [lo, hi], log_uniform [lo, hi] (lo > 0), integers [lo, hi]
    (both included), choice [a, b, ...], or segment [p0, p1] (a point uniform on the segment
    between two equal-length vectors: a position along a line)."""

    kind: str
    args: tuple


@dataclasses.dataclass(frozen=True)
class RandomSection:
    # How many draws.
    count: int
    # Seed of the draws' generator.
    seed: int
    # Field path -> its Draw, in the file's order.
    fields: typing.Dict[str, Draw]


@dataclasses.dataclass(frozen=True)
class Criterion:
    """A summary key's test for a success: equals v, below x (<), above x (>), at_most x (<=),
    at_least x (>=)."""

    key: str
    test: str
    value: typing.Any


@dataclasses.dataclass
class SweepSpec:
    # The base scenario as raw YAML data (a mapping).
    base: dict
    # Where the base came from (a file path, or "inline"), for messages.
    base_source: str
    # Field path -> value, the same for every run.
    fixed: typing.Dict[str, typing.Any]
    # Field path -> the list of its values.
    grid: typing.Dict[str, list]
    # Each a mapping field path -> value.
    points: typing.List[dict]
    random: typing.Optional[RandomSection]
    success: typing.List[Criterion]


@dataclasses.dataclass(frozen=True)
class RunSpec:
    # Position in the sweep, from 0.
    index: int
    # index and a short hash of the scenario, e.g. 0007-3fa2b9c1.
    run_id: str
    # The swept fields of this run: field path -> its value in the run's scenario (the `set`
    # section's fields are not swept).
    overrides: typing.Dict[str, typing.Any]
    # The run's whole scenario as raw YAML data.
    scenario: dict

    def scenario_yaml(self) -> str:
        return yaml.safe_dump(self.scenario, sort_keys=False)


def _error(source: str, where: str, message: str) -> ScenarioError:
    return ScenarioError(f"{source}: {where}: {message}")


def set_path(data, path: str, value):
    """A deep copy of raw YAML `data` with the field at dotted `path` set to `value`. A missing
    mapping key is added (a missing mapping on the way too); a list index must exist. Raises
    ValueError naming the part of the path that does not fit."""
    data = copy.deepcopy(data)
    keys = path.split(".")
    if not path or any(k == "" for k in keys):
        raise ValueError(f"{path!r} is not a dotted key path")
    node = data
    for depth, key in enumerate(keys):
        last = depth == len(keys) - 1
        where = ".".join(keys[: depth + 1])
        if isinstance(node, list):
            if not key.isdigit() or int(key) >= len(node):
                raise ValueError(f"{where}: no item {key} in a list of {len(node)}")
            key = int(key)
        elif isinstance(node, dict):
            if not last and not isinstance(node.get(key, {}), (dict, list)):
                raise ValueError(f"{where}: is {node[key]!r}, not a mapping or a list")
            if not last and key not in node:
                if keys[depth + 1].isdigit():
                    raise ValueError(f"{where}: missing, so it has no item {keys[depth + 1]}")
                node[key] = {}
        else:
            raise ValueError(f"{where}: cannot go into {node!r}")
        if last:
            node[key] = copy.deepcopy(value)
        else:
            node = node[key]
    return data


def get_path(data, path: str):
    """The value at dotted `path` in raw YAML `data` (KeyError or IndexError if absent)."""
    for key in path.split("."):
        data = data[int(key)] if isinstance(data, list) else data[key]
    return data


def _mapping(value, source: str, where: str) -> dict:
    if not isinstance(value, dict):
        raise _error(source, where, f"expected a mapping, got {value!r}")
    for key in value:
        if not isinstance(key, str) or not key:
            raise _error(source, where, f"expected field paths as keys, got {key!r}")
    return value


def _number(value, source: str, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _error(source, where, f"expected a finite number, got {value!r}")
    return value


def _parse_draw(raw, source: str, where: str) -> Draw:
    if not isinstance(raw, dict) or len(raw) != 1:
        raise _error(source, where, f"expected one of {{{', '.join(f'{k}: ...' for k in DRAW_KINDS)}}}, got {raw!r}")
    ((kind, args),) = raw.items()
    if kind not in DRAW_KINDS:
        raise _error(source, where, f"unknown draw {kind!r}; expected one of {', '.join(DRAW_KINDS)}")
    where = f"{where}.{kind}"
    if not isinstance(args, list) or len(args) < 2 or (kind != "choice" and len(args) != 2):
        raise _error(source, where, f"expected {'a list of at least 2 values' if kind == 'choice' else '[low, high]'}, got {args!r}")
    if kind in ("uniform", "log_uniform", "integers"):
        lo, hi = (_number(a, source, where) for a in args)
        if not lo < hi:
            raise _error(source, where, f"expected low < high, got {args}")
        if kind == "log_uniform" and not lo > 0:
            raise _error(source, where, f"a log-uniform range must be positive, got {args}")
        if kind == "integers" and not all(isinstance(a, int) for a in args):
            raise _error(source, where, f"expected two integers, got {args}")
    if kind == "segment":
        ends = [[_number(x, source, where) for x in end] if isinstance(end, list) else None for end in args]
        if None in ends or len(ends[0]) != len(ends[1]) or not ends[0]:
            raise _error(source, where, f"expected two lists of numbers of the same length, got {args}")
    return Draw(kind, tuple(args))


def _parse_random(raw, source: str) -> RandomSection:
    raw = _mapping(raw, source, "random")
    for key in raw:
        if key not in ("count", "seed", "fields"):
            raise _error(source, f"random.{key}", "unknown key; expected one of count, seed, fields")
    for key in ("count", "seed"):
        value = raw.get(key)
        if isinstance(value, bool) or not isinstance(value, int) or value < (1 if key == "count" else 0):
            raise _error(source, f"random.{key}", f"expected {'a positive' if key == 'count' else 'a non-negative'} integer, got {value!r}")
    fields = _mapping(raw.get("fields"), source, "random.fields")
    if not fields:
        raise _error(source, "random.fields", "expected at least one field to draw")
    draws = {path: _parse_draw(spec, source, f"random.fields.{path}") for path, spec in fields.items()}
    return RandomSection(raw["count"], raw["seed"], draws)


def _parse_success(raw, source: str) -> list:
    criteria = []
    for key, test in _mapping(raw, source, "success").items():
        where = f"success.{key}"
        if not isinstance(test, dict) or len(test) != 1 or next(iter(test)) not in CRITERIA:
            raise _error(source, where, f"expected one of {{{', '.join(f'{c}: value' for c in CRITERIA)}}}, got {test!r}")
        ((name, value),) = test.items()
        if name != "equals":
            _number(value, source, f"{where}.{name}")
        criteria.append(Criterion(key, name, value))
    return criteria


def _load_base(raw, source: str, folder: Path) -> tuple:
    if isinstance(raw, str):
        path = folder / raw
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as e:
            raise _error(source, "base", f"cannot read the scenario {path}: {getattr(e, 'strerror', None) or e}") from None
        try:
            base = yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise _error(source, "base", f"{path} is not valid YAML: {str(e).splitlines()[0]}") from None
        if not isinstance(base, dict):
            raise _error(source, "base", f"{path} is not a scenario mapping")
        return base, str(path)
    if isinstance(raw, dict):
        return raw, "inline"
    raise _error(source, "base", f"expected a scenario file (a path relative to the sweep file) or a mapping, got {raw!r}")


def load_sweep_text(text: str, source: str = "sweep", folder: Path = Path(".")) -> SweepSpec:
    """Parses a sweep file's text; `folder` is where a `base:` path is relative to. Raises
    ScenarioError in one line naming the file and the key."""
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ScenarioError(f"{source}: not valid YAML: {str(e).splitlines()[0]}") from None
    if not isinstance(raw, dict):
        raise ScenarioError(f"{source}: expected a sweep mapping with base and grid, points or random, got {raw!r}")
    for key in raw:
        if key not in SECTIONS:
            raise _error(source, str(key), f"unknown key; expected one of {', '.join(SECTIONS)}")
    if "base" not in raw:
        raise _error(source, "base", "missing: name the base scenario (a file or a mapping)")
    if not any(raw.get(key) for key in ("grid", "points", "random")):
        raise ScenarioError(f"{source}: nothing to vary; give a grid, points or random section")
    base, base_source = _load_base(raw["base"], source, Path(folder))
    fixed = _mapping(raw.get("set") or {}, source, "set")
    grid = _mapping(raw.get("grid") or {}, source, "grid")
    for path, values in grid.items():
        if not isinstance(values, list) or not values:
            raise _error(source, f"grid.{path}", f"expected a non-empty list of values, got {values!r}")
    points = raw.get("points") or []
    if not isinstance(points, list):
        raise _error(source, "points", f"expected a list of mappings, got {points!r}")
    for i, point in enumerate(points):
        _mapping(point, source, f"points[{i}]")
    random = _parse_random(raw["random"], source) if raw.get("random") else None
    success = _parse_success(raw.get("success") or {}, source)
    swept = [set(grid), set().union(*points) if points else set(), set(random.fields) if random else set()]
    for a, b in itertools.combinations(range(3), 2):
        both = swept[a] & swept[b]
        if both:
            raise _error(source, sorted(both)[0], f"varied by both {('grid', 'points', 'random')[a]} and {('grid', 'points', 'random')[b]}")
    return SweepSpec(base, base_source, fixed, grid, points, random, success)


def load_sweep(path) -> SweepSpec:
    """Loads a sweep file; ScenarioError (one line) for one that cannot be read or does not fit."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{path}: cannot read: {getattr(e, 'strerror', None) or e}") from None
    return load_sweep_text(text, str(path), path.parent)


def draw_values(draw: Draw, rng: np.random.Generator):
    """One value of `draw` from `rng` (plain Python numbers and lists, for YAML)."""
    if draw.kind == "uniform":
        lo, hi = draw.args
        return float(lo + (hi - lo) * rng.random())
    if draw.kind == "log_uniform":
        lo, hi = draw.args
        return float(lo * (hi / lo) ** rng.random())
    if draw.kind == "integers":
        lo, hi = draw.args
        return int(rng.integers(lo, hi + 1))
    if draw.kind == "choice":
        return copy.deepcopy(draw.args[int(rng.integers(len(draw.args)))])
    p0, p1 = (np.asarray(end, dtype=float) for end in draw.args)
    return (p0 + rng.random() * (p1 - p0)).tolist()


def random_points(section: typing.Optional[RandomSection]) -> list:
    """The random section's draws: `count` mappings field path -> value."""
    if section is None:
        return [{}]
    rng = np.random.default_rng(section.seed)
    return [{path: draw_values(draw, rng) for path, draw in section.fields.items()} for _ in range(section.count)]


def grid_points(grid: dict) -> list:
    """The cartesian product of the grid's lists, the last field varying fastest."""
    if not grid:
        return [{}]
    return [dict(zip(grid, values)) for values in itertools.product(*grid.values())]


def scenario_hash(scenario: dict) -> str:
    """8 hex digits of the SHA-256 of the scenario's canonical JSON."""
    text = json.dumps(scenario, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def expand(spec: SweepSpec) -> list:
    """Every run of the sweep, in order: for each random draw, for each grid point, each point."""
    base = spec.base
    for path, value in spec.fixed.items():
        base = _set_or_raise(base, path, value, "set")
    runs = []
    combos = itertools.product(random_points(spec.random), grid_points(spec.grid), spec.points or [{}])
    for index, (drawn, grid_point, point) in enumerate(combos):
        parts = (grid_point, point, drawn)
        scenario, paths = base, []
        for section, part in zip(("grid", "points", "random"), parts):
            for path, value in part.items():
                scenario = _set_or_raise(scenario, path, value, section)
                paths.append(path)
        # Each swept field as the run has it: a list a point gave, with the item a draw set.
        overrides = {path: copy.deepcopy(get_path(scenario, path)) for path in paths}
        runs.append(RunSpec(index, f"{index:04d}-{scenario_hash(scenario)}", overrides, scenario))
    return runs


def _set_or_raise(data, path: str, value, section: str):
    try:
        return set_path(data, path, value)
    except ValueError as e:
        raise ScenarioError(f"{section}.{path}: {e}") from None


def check_runs(runs: list) -> typing.Dict[str, Scenario]:
    """Every run's scenario validated (before anything runs): run id -> Scenario; ScenarioError
    naming the first bad run, its swept fields and the key otherwise."""
    checked = {}
    for run in runs:
        try:
            checked[run.run_id] = load_scenario_text(run.scenario_yaml(), "scenario")
        except ScenarioError as e:
            shown = json.dumps(run.overrides, separators=(", ", ": "))
            raise ScenarioError(f"run {run.run_id} {shown}: {e}") from None
    return checked


def success_failures(figures: typing.Optional[dict], criteria: list) -> typing.List[str]:
    """The criteria a run's figures (its summary's, and those derived from it) fail, each as one
    phrase (`max_contact_force_n 12.3 is not below 10`); a missing figure fails its criterion."""
    failures = []
    for c in criteria:
        value = (figures or {}).get(c.key)
        if value is None:
            failures.append(f"{c.key} missing")
            continue
        if c.test != "equals" and (isinstance(value, bool) or not isinstance(value, (int, float))):
            failures.append(f"{c.key} {value!r} is not a number")
            continue
        if not CRITERIA[c.test](value, c.value):
            failures.append(f"{c.key} {value:.4g} is not {c.test.replace('_', ' ')} {c.value}" if isinstance(value, float) else f"{c.key} {value!r} is not {c.test.replace('_', ' ')} {c.value!r}")
    return failures
