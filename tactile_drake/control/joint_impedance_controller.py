"""Joint impedance control of an elastic-joint arm (seed 000 section IV, eqs. 10-14)."""

import numpy as np
from pydrake import symbolic
from pydrake.systems.framework import Diagram

from tactile_drake.arms.description import MotorLoopGains
from tactile_drake.arms.elastic import ElasticArm
from tactile_drake.base.symbolic_blocks import SymbolicBlocks, if_else
from tactile_drake.control.joint_impedance import discrete_critically_damped_impedance, impedance_step
from tactile_drake.control.motor_loops import motor_pd_torque_nm, safe_hold_torque_nm


def motor_reference_for_link(link_reference_rad, gravity_torque_nm, spring_stiffness):
    """The motor angle that holds the link at its reference against gravity:
    theta_m = theta_l + tau_g / k_s. Only the model's gravity goes in: feeding the measured
    external torque back here would close a non-collocated link-position loop through the spring,
    which is unstable at these gains. Under an external torque the spring adds its own compliance
    1/k_s in series with the impedance's 1/K (2-4 % for K of 2-4 Nm/rad against k_s = 106)."""
    return np.asarray(link_reference_rad) + np.asarray(gravity_torque_nm) / spring_stiffness


def joint_impedance_step(x: dict, inputs: dict, time_s: float, inertia_kg_m2, k_s, gains: MotorLoopGains, period_s: float) -> dict:
    """One sample of the joint impedance controller in plain numpy, the reference its C++ update is
    tested against. `x`: the blocks (deflection, rate, compliant, command, hold, holding) before
    the sample; `inputs`: the input ports' values by name. Returns the blocks after it.

    At t = 0 (the observers' first sample) the compliant reference is theta_d and nothing else
    moves. Once the fault flag is up, the motors are held softly where they were at its first
    tick (`safe_hold_torque_nm`). Otherwise eq. (12) steps each joint's impedance
    (`impedance_step`, `discrete_critically_damped_impedance`), theta_c = theta_d + dtheta, and
    the motor loop tracks theta_c + tau_g / k_s (`motor_reference_for_link`)."""
    x = {name: np.array(value, dtype=float) for name, value in x.items()}
    desired, stiffness, gravity = (np.asarray(inputs[name], dtype=float) for name in ("desired_angles_rad", "stiffness_nm_per_rad", "model_gravity_torque_nm"))
    angles, rates = np.asarray(inputs["motor_angles_rad"], dtype=float), np.asarray(inputs["motor_velocities_rad_per_s"], dtype=float)
    if time_s == 0.0:
        return {**x, "compliant": desired}
    if inputs["fault"][0]:
        if not x["holding"][0]:
            x.update(hold=angles, holding=np.ones(1))
        return {**x, "command": safe_hold_torque_nm(x["hold"], angles, rates, stiffness, gains.motor_damping_nm_s_per_rad, gravity)}
    inertia = np.broadcast_to(np.asarray(inertia_kg_m2, dtype=float), desired.shape)
    steps = [impedance_step(s, e, *discrete_critically_damped_impedance(k, j, period_s)) for s, e, k, j in zip(zip(x["deflection"], x["rate"]), inputs["external_torque_nm"], stiffness, inertia)]
    deflection, rate = np.array(steps).T
    compliant = desired + deflection
    command = motor_pd_torque_nm(motor_reference_for_link(compliant, gravity, k_s), angles, rates, gains.motor_stiffness_nm_per_rad, gains.motor_damping_nm_s_per_rad, gravity)
    return {**x, "deflection": deflection, "rate": rate, "compliant": compliant, "command": command}


def critically_damped_impedance_expressions(stiffness, inertia: float, period_s: float):
    """`discrete_critically_damped_impedance` (A_d, B_d) as symbolic expressions of the stiffness
    (an Expression, N m/rad), the same closed form: omega = sqrt(K / J), D = 2 sqrt(K J)."""
    T = period_s
    omega = symbolic.sqrt(stiffness / inertia)
    decay = symbolic.exp(-omega * T)
    A_d = ((decay * (1.0 + omega * T), decay * T), (decay * (-(omega**2) * T), decay * (1.0 - omega * T)))
    B_d = ((1.0 - decay * (1.0 + omega * T)) / omega**2 / inertia, T * decay / inertia)
    return A_d, B_d


class JointImpedanceController(Diagram):
    """A critically damped impedance per joint, J dd(dtheta) + D d(dtheta) + K dtheta = tau_ext
    (eq. 10), discretised exactly (eqs. 12-14), turns the external torque into the compliant
    reference theta_c = theta_d + dtheta; a motor position loop (collocated) with gravity
    feed-forward tracks it through the spring. Stiffness can change while it runs (an input port); the
    damping follows as D = 2 sqrt(K J), so it stays critically damped.

    Once the fault monitor's flag rises, a sensor it reads may be the one that failed: it drops
    the external torque, holds the motors where they are then with the stiffness K of its input
    (the tracker's soft fault stiffness) and the gravity feed-forward (`safe_hold_torque_nm`).

    One sample is `joint_impedance_step`; here it is a discrete SymbolicVectorSystem
    (`base/symbolic_blocks.py`) that Drake evaluates in C++.

    Input ports:
        desired_angles_rad: theta_d, the link angles wanted.
        stiffness_nm_per_rad: K per joint.
        external_torque_nm, model_gravity_torque_nm: from the gravity observer.
        motor_angles_rad, motor_velocities_rad_per_s: from the encoders.
        fault: the fault monitor's flag (1: a sensor has failed).
    Output ports:
        motor_torque_command_nm: for the motor drive (the hold torque `hold_torque_nm` until the
            first sample after t = 0).
        compliant_angles_rad: theta_c.
    """

    def __init__(self, arm: ElasticArm, inertia_kg_m2, hold_torque_nm, gains: MotorLoopGains | None = None, period_s: float = 0.001):
        super().__init__()
        n = arm.num_joints
        k_s = arm.params.spring_stiffness_nm_per_rad
        gains = gains or arm.description.default_gains
        inertia = np.broadcast_to(np.asarray(inertia_kg_m2, dtype=float), (n,))
        ports = ("desired_angles_rad", "stiffness_nm_per_rad", "external_torque_nm", "model_gravity_torque_nm", "motor_angles_rad", "motor_velocities_rad_per_s")
        b = SymbolicBlocks(
            {**dict.fromkeys(ports, n), "fault": 1},
            {"deflection": n, "rate": n, "compliant": n, "command": n, "hold": n, "holding": 1},
            initial={"command": hold_torque_nm},
        )
        desired, stiffness, external, gravity, angles, rates = (b.input(name) for name in ports)
        with np.errstate(invalid="ignore", divide="ignore"):  # see gravity_observer: numpy's flags after object loops
            steps = []
            for i in range(n):
                A_d, B_d = critically_damped_impedance_expressions(stiffness[i], float(inertia[i]), period_s)
                steps.append(impedance_step((b.value("deflection")[i], b.value("rate")[i]), external[i], A_d, B_d))
            deflection, rate = np.array(steps, dtype=object).T
            compliant = desired + deflection
            command = motor_pd_torque_nm(motor_reference_for_link(compliant, gravity, k_s), angles, rates, gains.motor_stiffness_nm_per_rad, gains.motor_damping_nm_s_per_rad, gravity)
            holding = b.value("holding")[0] > 0.5
            hold = if_else(holding, b.value("hold"), angles)
            safe = safe_hold_torque_nm(hold, angles, rates, stiffness, gains.motor_damping_nm_s_per_rad, gravity)
            start, fault = b.time < 0.5 * period_s, b.input("fault")[0] > 0.5
            moving = symbolic.logical_and(symbolic.logical_not(start), symbolic.logical_not(fault))
            stopped = symbolic.logical_and(symbolic.logical_not(start), fault)
            updates = dict(
                deflection=if_else(moving, deflection, b.value("deflection")),
                rate=if_else(moving, rate, b.value("rate")),
                compliant=if_else(start, desired, if_else(fault, b.value("compliant"), compliant)),
                command=if_else(start, b.value("command"), if_else(fault, safe, command)),
                hold=if_else(stopped, hold, b.value("hold")),
                holding=if_else(stopped, 1.0, b.value("holding")),
            )
        outputs = {"motor_torque_command_nm": "command", "compliant_angles_rad": "compliant"}
        b.build_into(self, updates, outputs, period_s, "joint_impedance")
