"""The Python floor (`tactile-drake bench floor`, and a part of `tactile-drake bench`): what
pydrake's dispatch alone costs for each Python LeafSystem a diagram ticks, and so how near the
stock stand-in any diagram of Python systems at the sensors' rate can come.

An `IdleSystem` does the least a perception or control block does each tick: it reads one
vector input (the plant state), stores it as its discrete state, and offers that on an output
port that Drake serves from C++ (a state output port). It does no math. Adding idle systems to
the stock stand-in (`stock_stand_in.stand_in`) of a task's own run, side by side with the
stand-in alone, measures the wall time each adds per tick. Our diagram's Python systems, each of
them with more than one callback and real work, cost at least that; with the stand-in's wall
time per tick s, N of them at the same rate bound the ratio to stock below by 1 + N c / s.
"""

import time

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import BasicVector, LeafSystem

from tactile_drake.bench.stock_stand_in import stand_in

# Idle systems added to the stand-in: enough that their cost stands well above the noise (at 8
# and 16 it did not: 8.7, 11.7 and 9.9 s of wall time for 0, 8 and 16 on the wooden log).
IDLE_COUNTS = (0, 20, 40)


class IdleSystem(LeafSystem):
    """A Python system that only copies its input to its state at `period_s` (see the module).

    Input `plant_state` (the plant's state vector); output `state` (its copy, held). No equation
    of any paper: the cost of a Python LeafSystem's dispatch, and nothing else."""

    def __init__(self, size: int, period_s: float):
        super().__init__()
        self._input = self.DeclareVectorInputPort("plant_state", BasicVector(size))
        state = self.DeclareDiscreteState(size)
        self.DeclareStateOutputPort("state", state)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def _update(self, context, discrete_state) -> None:
        discrete_state.set_value(self._input.Eval(context))


def add_idle_systems(count: int, period_s: float):
    """`extra(builder, plant)` for `stand_in`: `count` IdleSystems on the plant's state."""

    def extra(builder, plant) -> None:
        state = plant.get_state_output_port()
        for i in range(count):
            idle = builder.AddNamedSystem(f"idle_{i}", IdleSystem(state.size(), period_s))
            builder.Connect(state, idle.GetInputPort("plant_state"))

    return extra


def python_system_count(diagram) -> int:
    """The diagram's leaf systems written in Python (pydrake's own are C++)."""
    return sum(1 for system in diagram.GetSystems() if not type(system).__module__.startswith("pydrake"))


def per_idle_system_us(counts, wall_s, ticks: float) -> float:
    """The least-squares slope of wall time against the number of idle systems, per tick, in µs:
    the cost of one more Python system's dispatch."""
    slope, _ = np.polyfit(np.asarray(counts, dtype=float), np.asarray(wall_s, dtype=float), 1)
    return float(1e6 * slope / ticks)


def floor_ratio(python_systems: int, per_system_us: float, stock_us_per_tick: float) -> float:
    """The least ratio to stock a diagram of `python_systems` at the stand-in's rate can reach:
    1 + N c / s (see the module)."""
    return 1.0 + python_systems * per_system_us / stock_us_per_tick


def python_floor(scenario, station, log: dict, simulated_s: float, repeats: int = 3, counts=IDLE_COUNTS) -> dict:
    """The stand-in of the run (`station`, `log`) with each of `counts` idle systems, alternated
    `repeats` times: per-system µs a tick, the stand-in's own µs a tick, our diagram's count of
    Python systems and the least ratio to stock that count allows."""
    period_s = scenario.sensor.period_s
    ticks = simulated_s / period_s
    diagrams = {count: stand_in(scenario, station, log, add_idle_systems(count, period_s)) for count in counts}
    walls = {count: [] for count in counts}
    for _ in range(repeats):
        for count, diagram in diagrams.items():
            simulator = Simulator(diagram)
            start = time.perf_counter()
            simulator.AdvanceTo(simulated_s)
            walls[count].append(time.perf_counter() - start)
    median = {count: float(np.median(w)) for count, w in walls.items()}
    per_system = per_idle_system_us(list(median), list(median.values()), ticks)
    stock_us = 1e6 * median[counts[0]] / ticks
    ours = python_system_count(station.diagram)
    return {
        "idle_systems": list(counts),
        "wall_s": [median[count] for count in counts],
        "per_python_system_us_per_tick": round(per_system, 2),
        "stock_us_per_tick": round(stock_us, 2),
        "python_systems_in_ours": ours,
        "floor_ratio_vs_stock": round(floor_ratio(ours, per_system, stock_us), 3),
        "simulated_s": simulated_s,
        "repeats": repeats,
    }
