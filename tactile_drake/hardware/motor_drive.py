"""The motor and harmonic drive: torque limit and Coulomb friction on the motor side, as Drake's
C++ systems."""

import numpy as np
from pydrake import symbolic
from pydrake.symbolic import MakeVectorVariable
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Saturation, SymbolicVectorSystem

from tactile_drake.arms.elastic import ElasticArm
from tactile_drake.hardware.hardware_diagram import HardwareDiagram, hardware_diagram


def friction_force_expressions(arm: ElasticArm, state) -> list:
    """`friction.coulomb_friction_nm` as symbolic expressions of the plant state's symbols
    `state` = [q; v]: the motor drives' smoothed Coulomb friction, -tau_c tanh(omega / omega_s),
    on each motor joint's velocity, a plant generalized force (nv entries, zero but on the motor
    joints). The same operations on the same constants; Drake's tanh is the C library's, which
    differs from numpy's in the last bit for about a quarter of the arguments."""
    p = arm.params
    velocity = np.asarray(state)[arm.num_positions :]
    force = [symbolic.Expression(0.0)] * arm.num_velocities
    coulomb = -np.asarray(p.coulomb_friction_nm, dtype=float)
    for i, v in enumerate(arm.motor_v):
        force[v] = float(coulomb[i]) * symbolic.tanh(velocity[v] / float(p.friction_velocity_rad_per_s))
    return force


def motor_drive(arm: ElasticArm) -> HardwareDiagram:
    """The joint motors, a Diagram of Drake's C++ systems named "motor_drive": the command,
    saturated at the motor's limit (a Saturation), drives the motor side (the plant's actuators
    sit on the `jN_motor` joints); the drive's Coulomb friction acts there too (a
    SymbolicVectorSystem of `friction_force_expressions`). Its viscous friction is the motor
    joints' damping in the model file.

    Input ports:
        motor_torque_command_nm: link-side motor torques, N m, one per joint.
        plant_state: the plant's [q; v] (rad, rad/s).
    Output ports:
        actuation: the saturated command (N m), for the plant's actuation input.
        friction_generalized_force: Coulomb friction as a plant generalized force (N m), nv entries.
    """
    limit = np.asarray(arm.params.motor_torque_limit_nm, dtype=float)
    state = MakeVectorVariable(arm.num_positions + arm.num_velocities, "plant_state")
    builder = DiagramBuilder()
    saturation = builder.AddNamedSystem("torque_limit", Saturation(-limit, limit))
    friction = builder.AddNamedSystem("coulomb_friction", SymbolicVectorSystem(input=state, output=friction_force_expressions(arm, state)))
    builder.ExportInput(saturation.get_input_port(), "motor_torque_command_nm")
    builder.ExportInput(friction.get_input_port(), "plant_state")
    builder.ExportOutput(saturation.get_output_port(), "actuation")
    builder.ExportOutput(friction.get_output_port(), "friction_generalized_force")
    return hardware_diagram(builder, "motor_drive")
