"""A LeafSystem whose discrete state is a set of named blocks, the ones it outputs served by C++."""

import numpy as np
from pydrake.systems.framework import LeafSystem


class DiscreteBlocksSystem(LeafSystem):
    """Base for periodic systems: declare named state blocks once, output any of them, and read
    or write them by name in the update.

    A block that is an output port is a discrete-state group of its own, and the port is a state
    output port: Drake serves it in C++, with no Python call (a Python output costs a callback a
    tick for each reader's evaluation, 3-7 us and its dispatch). The other blocks share one group,
    read and written as one vector."""

    def _declare_blocks(self, sizes: dict, initial: dict | None = None, outputs: dict | None = None, any_outputs: dict | None = None) -> None:
        """`sizes`: block name -> length; `initial`: block name -> its value at the start (zeros
        otherwise); `outputs`: port name -> the block it outputs; `any_outputs`: port name -> a flag
        block, the port a 1-vector that is 1 while any of its entries is set."""
        initial, outputs, any_outputs = initial or {}, outputs or {}, any_outputs or {}
        exposed = set(outputs.values())
        self._internal = {}
        start = 0
        for name, size in sizes.items():
            if name not in exposed:
                self._internal[name] = slice(start, start + size)
                start += size
        x0 = np.zeros(start)
        for name, part in self._internal.items():
            if name in initial:
                x0[part] = initial[name]
        self._internal_group = self.DeclareDiscreteState(x0) if start else None
        self._groups = {}
        self._sizes = dict(sizes)
        for name, size in sizes.items():
            if name in exposed:
                value = np.zeros(size)
                value[:] = initial.get(name, 0.0)
                self._groups[name] = self.DeclareDiscreteState(value)
        # A flag block's "any" is a group of its own too, kept by `_write_blocks`.
        self._any_groups = {}
        for block in dict.fromkeys(any_outputs.values()):
            self._any_groups[block] = self.DeclareDiscreteState([float(np.any(initial.get(block, 0.0)))])
        for port, block in outputs.items():
            self.DeclareStateOutputPort(port, self._groups[block])
        for port, block in any_outputs.items():
            self.DeclareStateOutputPort(port, self._any_groups[block])

    def block_names(self) -> tuple:
        """The names of the state blocks."""
        return (*self._internal, *self._groups)

    def _read_blocks(self, context) -> dict:
        """name -> the block's values: copies (the internal blocks views of one copy of their
        group; the blocks do not overlap), so that writing into one changes neither the context
        nor another block."""
        values = context.get_discrete_state()
        blocks = {}
        if self._internal_group is not None:
            x = values.value(self._internal_group).copy()
            blocks = {name: x[part] for name, part in self._internal.items()}
        for name, group in self._groups.items():
            blocks[name] = values.value(group).copy()
        return blocks

    def _write_blocks(self, discrete_state, blocks: dict) -> None:
        """Writes the given blocks (scalars broadcast) into an update's `discrete_state`; the
        others keep the values the update began with. (Each group is written in one call: an
        array whole, a scalar by its index; pybind converts a list 3 us slower than an array.)"""
        internal = None
        for name, value in blocks.items():
            part = self._internal.get(name)
            if part is not None:
                if internal is None:
                    internal = discrete_state.get_mutable_value(self._internal_group)
                internal[part] = value
            elif not hasattr(value, "__len__") and self._sizes[name] == 1:
                discrete_state.get_mutable_vector(self._groups[name]).SetAtIndex(0, float(value))
            else:
                value = np.asarray(value, dtype=float)
                discrete_state.set_value(self._groups[name], value if value.ndim else np.full(self._sizes[name], value))
            if name in self._any_groups:
                discrete_state.get_mutable_vector(self._any_groups[name]).SetAtIndex(0, float(np.any(value)))
