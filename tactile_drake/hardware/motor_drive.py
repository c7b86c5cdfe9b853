"""The motor and harmonic drive: torque limit and Coulomb friction on the motor side."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from tactile_drake.arms.elastic import ElasticArm
from tactile_drake.hardware.friction import coulomb_friction_nm


class MotorDrive(LeafSystem):
    """The joint motors: the command, saturated at the motor's limit, drives the motor side
    (the plant's actuators sit on the `jN_motor` joints); the drive's Coulomb friction acts there
    too. Its viscous friction is the motor joints' damping in the model file.

    Input ports:
        motor_torque_command_nm: link-side motor torques, one per joint.
        plant_state: the plant's [q; v] (rad, rad/s).
    Output ports:
        actuation: the saturated command (Nm), for the plant's actuation input.
        friction_generalized_force: Coulomb friction as a plant generalized force (Nm), nv entries.
    """

    def __init__(self, arm: ElasticArm):
        super().__init__()
        self._arm = arm
        n = arm.num_joints
        self._command_port = self.DeclareVectorInputPort("motor_torque_command_nm", n)
        self._state_port = self.DeclareVectorInputPort(
            "plant_state", arm.num_positions + arm.num_velocities
        )
        self.DeclareVectorOutputPort("actuation", n, self._calc_actuation, {self._command_port.ticket()})
        self.DeclareVectorOutputPort(
            "friction_generalized_force", arm.num_velocities, self._calc_friction, {self._state_port.ticket()}
        )

    def _calc_actuation(self, context, output):
        limit = self._arm.params.motor_torque_limit_nm
        output.SetFromVector(np.clip(self._command_port.Eval(context), -limit, limit))

    def _calc_friction(self, context, output):
        arm = self._arm
        v = self._state_port.Eval(context)[arm.num_positions :]
        force = np.zeros(arm.num_velocities)
        force[arm.motor_v] = coulomb_friction_nm(
            v[arm.motor_v], arm.params.coulomb_friction_nm, arm.params.friction_velocity_rad_per_s
        )
        output.SetFromVector(force)
