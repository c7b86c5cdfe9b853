"""Joint encoders: quantised angles and their backward-difference rates."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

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
        # Discrete state: [motor angle now, motor angle one sample ago, link angle now].
        self._reading = self.DeclareDiscreteState(3 * n)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._sample)
        self.DeclareInitializationDiscreteUpdateEvent(self._initialize)
        self.DeclareStateOutputPort("state", self._reading)  # for logs
        self.DeclareVectorOutputPort("motor_angles_rad", n, self._calc_angles, {self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "motor_velocities_rad_per_s", n, self._calc_rates, {self.xd_ticket()}
        )
        if self._has_link:
            self.DeclareVectorOutputPort(
                "link_angles_rad", n, self._calc_link_angles, {self.xd_ticket()}
            )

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

    def _initialize(self, context, discrete_state):
        motor, link = self._read(context)
        discrete_state.get_mutable_vector().SetFromVector(np.concatenate([motor, motor, link]))

    def _sample(self, context, discrete_state):
        n = self._arm.num_joints
        previous = context.get_discrete_state_vector().value()[:n]
        motor, link = self._read(context)
        discrete_state.get_mutable_vector().SetFromVector(np.concatenate([motor, previous, link]))

    def _calc_angles(self, context, output: BasicVector):
        output.SetFromVector(context.get_discrete_state_vector().value()[: self._arm.num_joints])

    def _calc_rates(self, context, output: BasicVector):
        n = self._arm.num_joints
        x = context.get_discrete_state_vector().value()
        output.SetFromVector((x[:n] - x[n : 2 * n]) / self._period_s)

    def _calc_link_angles(self, context, output: BasicVector):
        n = self._arm.num_joints
        output.SetFromVector(context.get_discrete_state_vector().value()[2 * n :])
