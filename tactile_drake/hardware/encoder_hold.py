"""The sample-and-hold that every sampled encoder shares: its readings held between samples, the
first of them the reading of the plant's start state."""

import numpy as np
from pydrake.symbolic import MakeVectorVariable
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, LinearSystem, Multiplexer, SymbolicVectorSystem

from tactile_drake.hardware.hardware_diagram import HardwareDiagram
from tactile_drake.hardware.sensor_model import quantize, quantized_expressions


def reading_hold(size: int, period_s: float) -> LinearSystem:
    """A discrete LinearSystem (C++) that holds its input from one sample to the next: x' = u,
    y = x, a zero-order hold whose start value `configure_default_state` sets."""
    return LinearSystem(np.zeros((size, size)), np.eye(size), np.eye(size), np.zeros((size, size)), period_s)


def rate_system(readings: int, period_s: float, rate_of) -> SymbolicVectorSystem:
    """A discrete SymbolicVectorSystem (C++) whose state is the rates of `readings` readings: at
    each sample r' = rate_of(r, now, held) from the reading now and the one held from the sample
    before (its input, [now; held]); its output the rates."""
    rates, now, held = (MakeVectorVariable(readings, name) for name in ("rate_rad_per_s", "now_rad", "held_rad"))
    return SymbolicVectorSystem(state=rates, input=np.concatenate([now, held]), dynamics=[rate_of(r, a, b) for r, a, b in zip(rates, now, held)], output=rates, time_period=period_s)


def add_sampled_readings(builder: DiagramBuilder, plant_state_size: int, channels: list, period_s: float, rate_of):
    """The readings of `channels` ((position indices, resolution) each; the first one's rates
    too) from the exported input "plant_state": a stateless SymbolicVectorSystem quantises them
    (`sensor_model.quantize`'s arithmetic), a `reading_hold` each holds them between samples, and
    `rate_system` gives the first channel's rates. Returns (the holds as SampledEncoders keeps
    them, the rates system)."""
    state = MakeVectorVariable(plant_state_size, "plant_state")
    readings = [quantized_expressions(state[np.asarray(indices)], resolution) for indices, resolution in channels]
    quantizer = builder.AddNamedSystem("quantizer", SymbolicVectorSystem(input=state, output=np.concatenate(readings)))
    builder.ExportInput(quantizer.get_input_port(), "plant_state")
    split = builder.AddNamedSystem("channels", Demultiplexer([len(r) for r in readings]))
    builder.Connect(quantizer.get_output_port(), split.get_input_port())
    holds = []
    for k, ((indices, resolution), reading) in enumerate(zip(channels, readings)):
        hold = builder.AddNamedSystem(f"hold_{k}", reading_hold(len(reading), period_s))
        builder.Connect(split.get_output_port(k), hold.get_input_port())
        holds.append((hold, np.asarray(indices), resolution))
    n = len(readings[0])
    rates = builder.AddNamedSystem("rates", rate_system(n, period_s, rate_of))
    pair = builder.AddNamedSystem("now_and_held", Multiplexer([n, n]))
    builder.Connect(split.get_output_port(0), pair.get_input_port(0))
    builder.Connect(holds[0][0].get_output_port(), pair.get_input_port(1))
    builder.Connect(pair.get_output_port(), rates.get_input_port())
    return holds, rates



class SampledEncoders(HardwareDiagram):
    """Encoders sampled every period, as a Diagram of Drake's C++ systems (the readings' holds are
    `reading_hold`s). A real encoder's first sample is taken at power-up, before the arm moves;
    here it is each hold's start value, the quantised reading of the plant's default positions:
    `set_start_positions` sets it, and every task's start (`set_resting_start`, `set_wam_start`)
    calls it after it sets the plant's default state."""

    def _keep_holds(self, holds: list) -> None:
        """`holds`: (LinearSystem, position indices, resolution) of each held reading."""
        self._holds = holds

    def set_start_positions(self, positions) -> None:
        """The readings at the start: the plant's positions `positions` (its q), quantised."""
        q = np.asarray(positions, dtype=float)
        for hold, indices, resolution in self._holds:
            hold.configure_default_state(quantize(q[indices], resolution))


def build_sampled_encoders(builder: DiagramBuilder, holds: list, start_positions, name: str) -> SampledEncoders:
    """The systems of `builder` (its ports exported) built into SampledEncoders named `name`, its
    holds (as `SampledEncoders._keep_holds`) started at `start_positions`."""
    encoders = SampledEncoders()
    encoders._keep_holds(holds)
    encoders.set_start_positions(start_positions)
    builder.BuildInto(encoders)
    encoders.set_name(name)
    return encoders
