"""Incremental encoders of a rigid-joint arm: quantised angles and filtered backward-difference
rates."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from tactile_drake.base.filters import low_pass_step
from tactile_drake.hardware.sensor_model import quantize


def filtered_rate_step(rate, angle_now, angle_before, period_s: float, cutoff_hz: float):
    """One sample of a first-order low-pass (cutoff `cutoff_hz`: a time constant of 1 / (2 pi f))
    on the backward difference of two angle readings."""
    return low_pass_step(rate, (angle_now - angle_before) / period_s, 1.0 - np.exp(-2.0 * np.pi * cutoff_hz * period_s))


class IncrementalEncoders(LeafSystem):
    """Incremental encoders on every joint of a rigid arm, sampled every `period_s`: the angle
    quantised to `resolution_rad`, the rate the backward difference of successive readings
    through a first-order low-pass at `rate_cutoff_hz`. The outputs hold between samples.

    Input ports:
        plant_state: the plant's [q; v] (rad, rad/s).
    Output ports:
        joint_angles_rad: the readings of the joints `position_indices` (rad).
        joint_velocities_rad_per_s: their filtered rates (rad/s).
    """

    def __init__(self, num_positions: int, num_velocities: int, position_indices, resolution_rad: float,
                 period_s: float = 0.001, rate_cutoff_hz: float = 50.0):
        super().__init__()
        self._nq, self._q_index = num_positions, np.asarray(position_indices)
        self._resolution, self._period, self._cutoff = resolution_rad, period_s, rate_cutoff_hz
        n = len(self._q_index)
        self._n = n
        self._state_port = self.DeclareVectorInputPort("plant_state", num_positions + num_velocities)
        # Discrete state, each output its own group, served by C++ (a state output port): the
        # angle readings and their filtered rates.
        self._angles = self.DeclareDiscreteState(n)
        self._rates = self.DeclareDiscreteState(n)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._sample)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclareStateOutputPort("joint_angles_rad", self._angles)
        self.DeclareStateOutputPort("joint_velocities_rad_per_s", self._rates)

    def _read(self, context):
        q = self._state_port.Eval(context)[: self._nq]
        return quantize(q[self._q_index], self._resolution)

    def _initialize(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._angles).SetFromVector(self._read(context))
        discrete_state.get_mutable_vector(self._rates).SetFromVector(np.zeros(self._n))

    def _sample(self, context, discrete_state):
        before = context.get_discrete_state(self._angles).value()
        angle = self._read(context)
        rate = filtered_rate_step(context.get_discrete_state(self._rates).value(), angle, before, self._period, self._cutoff)
        discrete_state.get_mutable_vector(self._angles).SetFromVector(angle)
        discrete_state.get_mutable_vector(self._rates).SetFromVector(rate)
