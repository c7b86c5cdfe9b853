"""The desired tip trajectory as a signal of time."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem


class TipTrajectorySource(LeafSystem):
    """A planar tip path in time (e.g. `trajectories.CircleThenDwell`).

    Output ports:
        tip_desired: [x_d (m, 2), x_d' (m/s, 2), x_d'' (m/s^2, 2)] at the context's time.
    """

    def __init__(self, path):
        super().__init__()
        self._path = path
        self.DeclareVectorOutputPort("tip_desired", 6, self._calc, {self.time_ticket()})

    def _calc(self, context, output: BasicVector):
        output.SetFromVector(np.concatenate(self._path.at(context.get_time())))
