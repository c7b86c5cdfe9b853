"""A six-axis wrist force/torque sensor: the plant's reaction force at the weld that holds the
tip below it, with white noise (seed 002's contact force f)."""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, LeafSystem


def quantized_reading(force_n, resolution_n, range_n):
    """What the acquisition gives of `force_n`: rounded to each channel's step, then held within
    its range."""
    force, step, top = (np.asarray(a, dtype=float) for a in (force_n, resolution_n, range_n))
    return np.clip(np.floor(force / step + 0.5) * step, -top, top)


class WristForceTorqueSensor(LeafSystem):
    """What a six-axis sensor between the last link and the tip reads.

    The plant's reaction force at the sensor's weld joint is the spatial force F_CJc the link
    applies to the tip (the joint's child) at the sensor frame. For the tip, F_CJc plus the
    contact force on it equals its mass times its acceleration; the contact force on the tip is
    minus the force f it exerts on the environment, so F_CJc = f + m_tip a_tip. The tip is light
    (0.02 kg, below 0.1 N of inertial force in the seed's free motion), so f is read as F_CJc:
    the force the tip exerts on what it touches, in the sensor frame. It never comes from
    contact results.

    Input ports:
        reaction_forces: the plant's reaction forces (a list of SpatialForce, one per joint).
        noise: six standard normal samples (torque then force).
    Output ports:
        force_S_n: force on the environment, sensor frame, N, plus noise of std `force_noise_n`
            (one for all channels, or x, y, z); given `force_resolution_n` and
            `force_range_n`, rounded to each channel's step and held within its range
            (`quantized_reading`).
        torque_S_nm: the moment about the sensor's origin, N m, plus noise of std
            `torque_noise_nm`.
    """

    def __init__(self, plant: MultibodyPlant, sensor_joint_index, force_noise_n, torque_noise_nm: float, force_resolution_n=None, force_range_n=None):
        super().__init__()
        self._joint = int(sensor_joint_index)
        # The acquisition's step and range per force channel (x, y, z), or None: unquantised.
        self._resolution = None if force_resolution_n is None else np.broadcast_to(np.asarray(force_resolution_n, dtype=float), 3)
        self._range = None if force_range_n is None else np.broadcast_to(np.asarray(force_range_n, dtype=float), 3)
        # One standard deviation for all three channels, or one each (x, y, z).
        self._noise_std = np.concatenate([np.broadcast_to(torque_noise_nm, 3), np.broadcast_to(force_noise_n, 3)]).astype(float)
        self._reaction_port = self.DeclareAbstractInputPort(
            "reaction_forces", plant.get_reaction_forces_output_port().Allocate()
        )
        self._noise_port = self.DeclareVectorInputPort("noise", 6)
        reads = {self._reaction_port.ticket(), self._noise_port.ticket()}
        self.DeclareVectorOutputPort("force_S_n", 3, self._calc_force, reads)
        self.DeclareVectorOutputPort("torque_S_nm", 3, self._calc_torque, reads)

    def _wrench(self, context) -> np.ndarray:
        F = self._reaction_port.Eval(context)[self._joint]
        return F.get_coeffs() + self._noise_std * self._noise_port.Eval(context)

    def _calc_force(self, context, output: BasicVector):
        force = self._wrench(context)[3:]
        if self._resolution is not None:
            force = quantized_reading(force, self._resolution, self._range)
        output.SetFromVector(force)

    def _calc_torque(self, context, output: BasicVector):
        output.SetFromVector(self._wrench(context)[:3])
