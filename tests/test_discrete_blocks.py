"""Named discrete-state blocks: the outputs served from the state (state output ports, no Python
call), a partial write keeping the other blocks, the flag block's "any" kept with it."""

import numpy as np
from pydrake.systems.analysis import Simulator

from tactile_drake.base.discrete_blocks import DiscreteBlocksSystem


class Counter(DiscreteBlocksSystem):
    """Counts samples; raises its flag at the third; keeps a constant it never writes."""

    def __init__(self):
        super().__init__()
        self._declare_blocks(
            {"count": 1, "kept": 2, "flags": 2, "twice": 1},
            initial={"kept": [4.0, 5.0], "count": 10.0},
            outputs={"count": "count", "flags": "flags", "twice": "twice"},
            any_outputs={"any_flag": "flags"},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(0.1, 0.0, self._update)

    def _update(self, context, discrete_state):
        x = self._read_blocks(context)
        count = x["count"][0] + 1.0
        x["kept"][:] = -1.0  # a read is a copy: changing it changes nothing
        blocks = {"count": count, "twice": 2.0 * count}
        if count >= 13.0:
            blocks["flags"] = [0.0, 1.0]
        self._write_blocks(discrete_state, blocks)


def _run(until_s):
    system = Counter()
    simulator = Simulator(system)
    simulator.AdvanceTo(until_s)
    return system, simulator.get_context()


def test_the_outputs_are_state_ports_and_hold_what_the_update_wrote():
    system, context = _run(0.15)  # updates at 0 and 0.1 s
    assert system.get_output_port(0).Eval(context)[0] == 12.0
    assert system.GetOutputPort("twice").Eval(context)[0] == 24.0
    np.testing.assert_array_equal(system.GetOutputPort("flags").Eval(context), [0.0, 0.0])
    assert system.GetOutputPort("any_flag").Eval(context)[0] == 0.0
    # An unwritten internal block keeps its initial value, though the update changed its copy.
    np.testing.assert_array_equal(system._read_blocks(context)["kept"], [4.0, 5.0])
    assert set(system.block_names()) == {"count", "kept", "flags", "twice"}


def test_the_flags_any_follows_the_flags():
    system, context = _run(0.25)  # the third update (at 0.2 s) counts 13 and raises a flag
    np.testing.assert_array_equal(system.GetOutputPort("flags").Eval(context), [0.0, 1.0])
    assert system.GetOutputPort("any_flag").Eval(context)[0] == 1.0


def test_each_output_is_a_state_group_of_its_own():
    """The internal blocks share one group; each output block, and the flags' "any", has its
    own, which its state output port serves."""
    system = Counter()
    assert system.num_discrete_state_groups() == 5
    context = system.CreateDefaultContext()
    assert system.GetOutputPort("count").Eval(context)[0] == 10.0  # the initial value, no update yet
    np.testing.assert_array_equal(system._read_blocks(context)["kept"], [4.0, 5.0])
