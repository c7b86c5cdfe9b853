"""The torque sensor's spring member between each motor and its link, and its reading."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from tactile_drake.arms.elastic import ElasticArm
from tactile_drake.hardware.sensor_model import TorqueSensorModel, sensor_reading_nm


def spring_torque_nm(arm: ElasticArm, x) -> np.ndarray:
    """tau_s = k_s (theta_m - theta_l) + d_s (omega_m - omega_l), from the plant state x = [q; v]."""
    q, v = x[: arm.num_positions], x[arm.num_positions :]
    p = arm.params
    return p.spring_stiffness_nm_per_rad * (q[arm.motor_q] - q[arm.link_q]) + (
        p.spring_damping_nm_s_per_rad * (v[arm.motor_v] - v[arm.link_v])
    )


def spring_force_matrix(arm: ElasticArm) -> np.ndarray:
    """G with G x the spring members' generalized force on the plant (nv x (nq + nv)), x = [q; v]:
    +tau_s on each link, -tau_s on its motor (`spring_torque_nm`). Linear, so that a C++ MatrixGain
    carries the coupling at every plant step instead of a Python calculation."""
    nq, p = arm.num_positions, arm.params
    G = np.zeros((arm.num_velocities, nq + arm.num_velocities))
    for i, (k, d) in enumerate(zip(p.spring_stiffness_nm_per_rad, p.spring_damping_nm_s_per_rad)):
        row = np.zeros(nq + arm.num_velocities)
        row[arm.motor_q[i]], row[arm.link_q[i]] = k, -k
        row[nq + arm.motor_v[i]], row[nq + arm.link_v[i]] = d, -d
        G[arm.link_v[i]] += row
        G[arm.motor_v[i]] -= row
    return G


class TorqueSensor(LeafSystem):
    """The optical torque sensors of seed 000 (section II), each on a spring member between the
    harmonic drive's output (motor side) and the link.

    The spring torque tau_s = k_s (theta_m - theta_l) + d_s (omega_m - omega_l) is the physics that
    couples the two sides: it drives the link by +tau_s and the motor by -tau_s (a MatrixGain of
    `spring_force_matrix` in the station carries that). The reading is tau_s through
    `sensor_model.sensor_reading_nm`: non-linearity, noise, saturation, quantisation.

    Input ports:
        plant_state: the plant's [q; v] (rad, rad/s).
        noise: standard normal samples, one per joint (a RandomSource fixes the sample rate).
    Output ports:
        measured_torque_nm: the sensors' readings, one per joint.
        spring_torque_nm: the true spring torques (ground truth, for logs and scores only).
    """

    def __init__(self, arm: ElasticArm, model: TorqueSensorModel):
        super().__init__()
        self._arm = arm
        self._model = model
        n = arm.num_joints
        self._state_port = self.DeclareVectorInputPort(
            "plant_state", arm.num_positions + arm.num_velocities
        )
        self._noise_port = self.DeclareVectorInputPort("noise", n)
        self.DeclareVectorOutputPort("measured_torque_nm", n, self._calc_reading, {self._state_port.ticket(), self._noise_port.ticket()})
        self.DeclareVectorOutputPort("spring_torque_nm", n, self._calc_spring, {self._state_port.ticket()})

    def _spring(self, context):
        return spring_torque_nm(self._arm, self._state_port.Eval(context))

    def _calc_reading(self, context, output):
        output.SetFromVector(
            sensor_reading_nm(self._model, self._spring(context), self._noise_port.Eval(context))
        )

    def _calc_spring(self, context, output):
        output.SetFromVector(self._spring(context))
