"""Joint encoders: quantised angles and their backward-difference rates."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from tactile_drake.arms.elastic import ElasticArm
from tactile_drake.hardware.sensor_model import quantize


class Encoders(LeafSystem):
    """Incremental encoders on the motor side of every joint (and absolute ones on the link side
    where the arm has them), sampled every `period_s`.

    Input ports:
        plant_state: the plant's [q; v] (rad, rad/s).
    Output ports:
        motor_angles_rad: quantised motor-side angles, link-side units (after the gear).
        motor_velocities_rad_per_s: backward difference of successive readings.
        link_angles_rad: only where the arm has link-side encoders.
    """

    def __init__(self, arm: ElasticArm, period_s: float = 0.001):
        super().__init__()
        self._arm = arm
        self._period_s = period_s
        n = arm.num_joints
        self._has_link = arm.params.link_encoder_resolution_rad is not None
        self._state_port = self.DeclareVectorInputPort(
            "plant_state", arm.num_positions + arm.num_velocities
        )
        # Discrete state, each output its own group, served by C++ (a state output port): the
        # motor angles now, their backward-difference rates (computed at the sample), the link
        # angles now.
        self._angles = self.DeclareDiscreteState(n)
        self._rates = self.DeclareDiscreteState(n)
        self._link = self.DeclareDiscreteState(n)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._sample)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclareStateOutputPort("motor_angles_rad", self._angles)
        self.DeclareStateOutputPort("motor_velocities_rad_per_s", self._rates)
        if self._has_link:
            self.DeclareStateOutputPort("link_angles_rad", self._link)

    def _read(self, context):
        q = self._state_port.Eval(context)[: self._arm.num_positions]
        p = self._arm.params
        motor = quantize(q[self._arm.motor_q], p.motor_encoder_resolution_rad)
        link = (
            quantize(q[self._arm.link_q], p.link_encoder_resolution_rad)
            if self._has_link
            else np.zeros(self._arm.num_joints)
        )
        return motor, link

    def _write(self, discrete_state, motor, rates, link):
        discrete_state.get_mutable_vector(self._angles).SetFromVector(motor)
        discrete_state.get_mutable_vector(self._rates).SetFromVector(rates)
        discrete_state.get_mutable_vector(self._link).SetFromVector(link)

    def _initialize(self, context, discrete_state):
        motor, link = self._read(context)
        self._write(discrete_state, motor, np.zeros_like(motor), link)

    def _sample(self, context, discrete_state):
        previous = context.get_discrete_state(self._angles).value()
        motor, link = self._read(context)
        self._write(discrete_state, motor, (motor - previous) / self._period_s, link)
