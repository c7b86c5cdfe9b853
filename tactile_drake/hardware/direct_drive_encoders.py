"""Joint encoders of a rigid-joint arm: quantised angles and rates, read whenever sampled."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from tactile_drake.arms.rigid import RigidArm
from tactile_drake.hardware.sensor_model import quantize


class JointEncoders(LeafSystem):
    """The encoders of a direct-drive arm's joints: an absolute angle and the drive's own rate
    (a resolver-to-digital converter's velocity output, as direct-drive arms carry), each
    quantised. No state: a controller that samples them reads the values of that instant.

    Input ports:
        plant_state: the plant's [q; v] (rad, rad/s).
    Output ports:
        joint_angles_rad: the arm's joint angles, quantised to `angle_resolution_rad`.
        joint_velocities_rad_per_s: its joint rates, quantised to `velocity_resolution_rad_per_s`.
    """

    def __init__(self, arm: RigidArm, angle_resolution_rad: float, velocity_resolution_rad_per_s: float):
        super().__init__()
        self._arm = arm
        self._resolution = (angle_resolution_rad, velocity_resolution_rad_per_s)
        self._state_port = self.DeclareVectorInputPort("plant_state", arm.num_positions + arm.num_velocities)
        n = arm.num_joints
        self.DeclareVectorOutputPort("joint_angles_rad", n, self._calc_angles, {self._state_port.ticket()})
        self.DeclareVectorOutputPort("joint_velocities_rad_per_s", n, self._calc_rates, {self._state_port.ticket()})

    def _calc_angles(self, context, output: BasicVector):
        q = self._state_port.Eval(context)[: self._arm.num_positions]
        output.SetFromVector(quantize(q[self._arm.q], self._resolution[0]))

    def _calc_rates(self, context, output: BasicVector):
        v = self._state_port.Eval(context)[self._arm.num_positions :]
        output.SetFromVector(quantize(np.asarray(v)[self._arm.v], self._resolution[1]))
