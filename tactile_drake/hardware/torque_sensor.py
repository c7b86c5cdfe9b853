"""The torque sensor's spring member between each motor and its link, and its reading."""

import numpy as np
from pydrake.symbolic import MakeVectorVariable
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import MatrixGain, Multiplexer, SymbolicVectorSystem

from tactile_drake.arms.elastic import ElasticArm
from tactile_drake.hardware.hardware_diagram import HardwareDiagram, hardware_diagram
from tactile_drake.hardware.sensor_model import TorqueSensorModel, sensor_reading_expressions


def spring_torque_nm(arm: ElasticArm, x) -> np.ndarray:
    """tau_s = k_s (theta_m - theta_l) + d_s (omega_m - omega_l), from the plant state x = [q; v]."""
    q, v = x[: arm.num_positions], x[arm.num_positions :]
    p = arm.params
    return p.spring_stiffness_nm_per_rad * (q[arm.motor_q] - q[arm.link_q]) + (
        p.spring_damping_nm_s_per_rad * (v[arm.motor_v] - v[arm.link_v])
    )


def spring_deflection_matrix(arm: ElasticArm) -> np.ndarray:
    """D with D x = [theta_m - theta_l; omega_m - omega_l], the spring members' deflections and
    their rates (2n x (nq + nv)), x = [q; v]."""
    n, nq = arm.num_joints, arm.num_positions
    D = np.zeros((2 * n, nq + arm.num_velocities))
    for i in range(n):
        D[i, arm.motor_q[i]], D[i, arm.link_q[i]] = 1.0, -1.0
        D[n + i, nq + arm.motor_v[i]], D[n + i, nq + arm.link_v[i]] = 1.0, -1.0
    return D


def spring_gain_matrix(arm: ElasticArm) -> np.ndarray:
    """K = [diag(k_s) diag(d_s)] (n x 2n): tau_s = K D x (`spring_deflection_matrix`), the
    products and the sum `spring_torque_nm`'s, to the bit."""
    p = arm.params
    return np.hstack([np.diag(p.spring_stiffness_nm_per_rad), np.diag(p.spring_damping_nm_s_per_rad)]).astype(float)


def spring_force_matrix(arm: ElasticArm) -> np.ndarray:
    """G with G x the spring members' generalized force on the plant (nv x (nq + nv)), x = [q; v]:
    +tau_s on each link, -tau_s on its motor, tau_s = K D x (`spring_gain_matrix`,
    `spring_deflection_matrix`). Linear, so that a C++ MatrixGain carries the coupling at every
    plant step instead of a Python calculation."""
    n = arm.num_joints
    E = np.zeros((arm.num_velocities, n))  # each spring's torque onto its link and its motor
    for i in range(n):
        E[arm.link_v[i], i], E[arm.motor_v[i], i] = 1.0, -1.0
    return E @ spring_gain_matrix(arm) @ spring_deflection_matrix(arm)


def sensor_reading_system(model: TorqueSensorModel) -> SymbolicVectorSystem:
    """The readings of sensors rated `model` as a SymbolicVectorSystem (C++, no state, direct
    feedthrough): `sensor_model.sensor_reading_expressions`, the math of `sensor_reading_nm`.

    Input port (its only one): [tau_s (N m, one per joint); standard normal samples (one per
    joint)]. Output port: the readings, N m."""
    n = len(model.full_scale_nm)
    torque, noise = MakeVectorVariable(n, "spring_torque_nm"), MakeVectorVariable(n, "noise")
    return SymbolicVectorSystem(input=np.concatenate([torque, noise]), output=sensor_reading_expressions(model, torque, noise))


def torque_sensor(arm: ElasticArm, model: TorqueSensorModel) -> HardwareDiagram:
    """The optical torque sensors of seed 000 (section II), each on a spring member between the
    harmonic drive's output (motor side) and the link, as a Diagram of Drake's C++ systems named
    "torque_sensor".

    The spring torque tau_s = k_s (theta_m - theta_l) + d_s (omega_m - omega_l) is the physics that
    couples the two sides: it drives the link by +tau_s and the motor by -tau_s (a MatrixGain of
    `spring_force_matrix` in the station carries that). Here it is linear in the state, two
    MatrixGains (`spring_deflection_matrix`, then `spring_gain_matrix`: `spring_torque_nm`'s
    arithmetic); the reading is tau_s through `sensor_reading_system` (`sensor_reading_nm`:
    non-linearity, noise, saturation, quantisation), a SymbolicVectorSystem.

    What the logs record: the reading the observers and controllers used. A logger publishes at
    the end of a step; at t_k+1 it holds the reading that the discrete updates at t_k read, as
    the reading port gives it then. The plant's step from t_k is an unrestricted update (its
    sampled output ports, MultibodyPlantConfig.use_sampled_output_ports, are abstract state), and
    so is the noise source's draw at t_k; Drake does the unrestricted updates of t_k before the
    discrete ones, so those read the stepped state with the sample drawn at t_k, and neither
    changes before the publish at t_k+1: the logger is given the value the observers computed,
    from the cache (one evaluation a tick). A sample-and-hold in this Diagram would log the same
    numbers, bar the first row, and is left out; the first row, published at t = 0 before any
    update, is the initial state's reading with the noise source's initial sample, which nothing
    reads. Where that does not hold, the station logs a hold that the updates at t_k sample
    (`station.logged_torque_port`): with sensor faults (the fault block's reading moves with the
    time, which a publish sees one step on) and with use_sampled_output_ports false (the plant
    would step in the discrete updates: they would read the state before the step, the logger
    the one after). The observers read the reading as they always did: no sample's delay.

    Input ports:
        plant_state: the plant's [q; v] (rad, rad/s).
        noise: standard normal samples, one per joint (a RandomSource fixes the sample rate).
    Output ports:
        measured_torque_nm: the sensors' readings, N m, one per joint.
        spring_torque_nm: the true spring torques, N m (ground truth, for logs and scores only).
    """
    n = arm.num_joints
    builder = DiagramBuilder()
    deflection = builder.AddNamedSystem("spring_deflection", MatrixGain(spring_deflection_matrix(arm)))
    spring = builder.AddNamedSystem("spring_torque", MatrixGain(spring_gain_matrix(arm)))
    inputs = builder.AddNamedSystem("torque_and_noise", Multiplexer([n, n]))
    reading = builder.AddNamedSystem("reading", sensor_reading_system(model))
    builder.Connect(deflection.get_output_port(), spring.get_input_port())
    builder.Connect(spring.get_output_port(), inputs.GetInputPort("u0"))
    builder.Connect(inputs.get_output_port(), reading.get_input_port())
    builder.ExportInput(deflection.get_input_port(), "plant_state")
    builder.ExportInput(inputs.GetInputPort("u1"), "noise")
    builder.ExportOutput(reading.get_output_port(), "measured_torque_nm")
    builder.ExportOutput(spring.get_output_port(), "spring_torque_nm")
    return hardware_diagram(builder, "torque_sensor")
