"""A periodic system of named input and state blocks whose update is symbolic expressions: one
discrete SymbolicVectorSystem that Drake evaluates in C++, inside a Diagram with named ports."""

import numpy as np
from pydrake import symbolic
from pydrake.symbolic import MakeVectorVariable, Variable
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Demultiplexer, Multiplexer, SymbolicVectorSystem


def expression(value) -> symbolic.Expression:
    """`value` (a number, a Variable or an Expression) as an Expression."""
    return value if isinstance(value, symbolic.Expression) else symbolic.Expression(value)


def if_else(condition, then, otherwise):
    """Elementwise `then` where `condition` holds, else `otherwise` (arrays of expressions,
    formulas; scalars broadcast)."""
    condition, then, otherwise = np.broadcast_arrays(np.asarray(condition, dtype=object), np.asarray(then, dtype=object), np.asarray(otherwise, dtype=object))
    return np.array([symbolic.if_then_else(c, expression(a), expression(b)) for c, a, b in zip(condition.ravel(), then.ravel(), otherwise.ravel())], dtype=object).reshape(condition.shape)


def indicator(formulas):
    """1.0 where each formula holds, 0.0 elsewhere."""
    return if_else(formulas, 1.0, 0.0)


def any_of(flags):
    """1.0 where any of the 0/1 `flags` is 1 (their largest)."""
    flags = list(np.asarray(flags, dtype=object).ravel())
    largest = flags[0]
    for flag in flags[1:]:
        largest = symbolic.max(largest, flag)
    return largest


class SymbolicBlocks:
    """The symbols of a periodic system's named blocks, and its build.

    `inputs`: input port name -> size; `blocks`: state block name -> size; `initial`: block name ->
    its value at the start (zeros otherwise). `value(name)` is a block's value at the tick (its
    symbols, or where its start is not zero, its symbols plus that start: a SymbolicVectorSystem
    starts at zero, so such a block is held as its offset from its start), `input(name)` an input's
    symbols at the tick and `time` the tick's time. `build_into(diagram, updates, outputs, period_s)`
    builds the system: `updates` maps block names to their values after the tick (expressions of
    the inputs, the blocks' values and the time; a block not in it keeps its value), `outputs`
    maps output port names to blocks (or to expressions of the blocks' values), each a state
    output (no direct feedthrough).

    `computed(name, expressions)` gives symbols that stand for expressions of the inputs alone
    (and the time), computed once a tick by a stateless SymbolicVectorSystem ahead of the update:
    Drake evaluates an expression as the tree it is, so a subexpression the update uses several
    times (the model's gravity torque at the link angles: the gravity observer's update took 82
    us a tick with it inline, 50 us computed ahead) is evaluated once there instead of at every
    use.

    Drake 1.58 asks every system of a diagram with continuous state for its time derivatives, and
    a discrete SymbolicVectorSystem fails there: these systems serve diagrams whose state is all
    discrete (the elastic arm's, on SAP's discrete plant)."""

    def __init__(self, inputs: dict, blocks: dict, initial: dict | None = None):
        self._inputs = {name: MakeVectorVariable(size, name) for name, size in inputs.items()}
        self._symbols = {name: MakeVectorVariable(size, name) for name, size in blocks.items()}
        initial = initial or {}
        self._start = {name: np.broadcast_to(np.asarray(initial.get(name, 0.0), dtype=float), (size,)).copy() for name, size in blocks.items()}
        self.time = Variable("t")
        self._computed = {}  # name -> (its symbols, the expressions they stand for)

    def computed(self, name: str, expressions) -> np.ndarray:
        expressions = [expression(e) for e in expressions]
        symbols = MakeVectorVariable(len(expressions), name)
        self._computed[name] = (symbols, expressions)
        return symbols

    def input(self, name: str) -> np.ndarray:
        return self._inputs[name]

    def value(self, name: str) -> np.ndarray:
        start = self._start[name]
        symbols = self._symbols[name]
        return np.array([s + float(v) if v != 0.0 else expression(s) for s, v in zip(symbols, start)], dtype=object)

    def _held(self, name: str, value) -> list:
        """What the state holds for a block of this value: the value less the block's start."""
        value = np.broadcast_to(np.asarray(value, dtype=object), self._start[name].shape)
        return [expression(v) - float(s) if s != 0.0 else expression(v) for v, s in zip(value, self._start[name])]

    def build_into(self, diagram: Diagram, updates: dict, outputs: dict, period_s: float, name: str) -> None:
        unknown = set(updates) - set(self._symbols)
        if unknown:
            raise ValueError(f"updates of undeclared blocks: {sorted(unknown)}")
        state = np.concatenate(list(self._symbols.values()))
        dynamics = []
        for block, symbols in self._symbols.items():
            dynamics += self._held(block, updates[block]) if block in updates else list(symbols)
        # An output is a block, or expressions of the blocks' values (no input: no feedthrough).
        parts = [self.value(block) if isinstance(block, str) else np.asarray([expression(e) for e in block], dtype=object) for block in outputs.values()]
        output = np.concatenate(parts)
        builder = DiagramBuilder()
        inputs = list(self._inputs.values())
        sizes = [len(v) for v in inputs]
        if self._computed:
            inputs.append(np.concatenate([symbols for symbols, _ in self._computed.values()]))
            sizes.append(len(inputs[-1]))
        system = builder.AddNamedSystem("update", SymbolicVectorSystem(time=self.time, state=state, input=np.concatenate(inputs), dynamics=dynamics, output=output, time_period=period_s))
        mux = builder.AddNamedSystem("inputs", Multiplexer(sizes))
        builder.Connect(mux.get_output_port(), system.get_input_port())
        for index, port in enumerate(self._inputs):
            builder.ExportInput(mux.get_input_port(index), port)
        if self._computed:
            # The computed symbols from the same inputs: a second multiplexer feeds the stage.
            stage_inputs = builder.AddNamedSystem("stage_inputs", Multiplexer([len(v) for v in self._inputs.values()]))
            computed = np.concatenate([e for _, e in self._computed.values()])
            stage = builder.AddNamedSystem("computed", SymbolicVectorSystem(time=self.time, input=np.concatenate(list(self._inputs.values())), output=computed))
            builder.Connect(stage_inputs.get_output_port(), stage.get_input_port())
            builder.Connect(stage.get_output_port(), mux.get_input_port(len(self._inputs)))
            for index, port in enumerate(self._inputs):
                builder.ConnectInput(port, stage_inputs.get_input_port(index))
        demux = builder.AddNamedSystem("outputs", Demultiplexer([len(part) for part in parts]))
        builder.Connect(system.get_output_port(), demux.get_input_port())
        for index, port in enumerate(outputs):
            builder.ExportOutput(demux.get_output_port(index), port)
        builder.BuildInto(diagram)
        diagram.set_name(name)
