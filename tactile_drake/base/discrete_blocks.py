"""A LeafSystem whose discrete state is a set of named blocks, each readable as an output port."""

import numpy as np
from pydrake.systems.framework import LeafSystem


class DiscreteBlocksSystem(LeafSystem):
    """Base for periodic systems: declare named state blocks once, expose any as an output port,
    and read or write them by name in the update."""

    def _declare_blocks(self, sizes: dict, initial: dict | None = None) -> None:
        self._blocks = {}
        start = 0
        for name, size in sizes.items():
            self._blocks[name] = slice(start, start + size)
            start += size
        x0 = np.zeros(start)
        for name, value in (initial or {}).items():
            x0[self._blocks[name]] = value
        self.DeclareDiscreteState(x0)

    def _declare_block_output(self, port_name: str, block: str):
        part = self._blocks[block]

        def calc(context, output):
            output.SetFromVector(context.get_discrete_state_vector().value()[part])

        return self.DeclareVectorOutputPort(port_name, part.stop - part.start, calc, {self.xd_ticket()})

    def _declare_any_output(self, port_name: str, block: str):
        """A 1-vector output: 1 when any entry of the flag block `block` is set."""
        part = self._blocks[block]

        def calc(context, output):
            output.SetFromVector([float(context.get_discrete_state_vector().value()[part].any())])

        return self.DeclareVectorOutputPort(port_name, 1, calc, {self.xd_ticket()})

    def _read_blocks(self, context) -> dict:
        """name -> the block's values: views of one copy of the state (the blocks do not
        overlap), so that writing into one changes neither the context nor another block."""
        x = context.get_discrete_state_vector().value().copy()
        return {name: x[part] for name, part in self._blocks.items()}

    def _write_blocks(self, discrete_state, blocks: dict) -> None:
        x = discrete_state.get_mutable_vector().get_mutable_value()
        for name, value in blocks.items():
            x[self._blocks[name]] = value
