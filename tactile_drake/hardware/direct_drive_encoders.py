"""Joint encoders of a rigid-joint arm: quantised angles and rates, read whenever sampled."""

import numpy as np
from pydrake.symbolic import MakeVectorVariable
from pydrake.systems.primitives import SymbolicVectorSystem

from tactile_drake.arms.rigid import RigidArm
from tactile_drake.hardware.hardware_diagram import HardwareDiagram, symbolic_hardware
from tactile_drake.hardware.sensor_model import quantized_expressions


def joint_encoders(arm: RigidArm, angle_resolution_rad: float, velocity_resolution_rad_per_s: float) -> HardwareDiagram:
    """The encoders of a direct-drive arm's joints: an absolute angle and the drive's own rate
    (a resolver-to-digital converter's velocity output, as direct-drive arms carry), each
    quantised (`sensor_model.quantize`). No state: a controller that samples them reads the values
    of that instant. A SymbolicVectorSystem (C++) named "encoders".

    Input ports:
        plant_state: the plant's [q; v] (rad, rad/s).
    Output ports:
        joint_angles_rad: the arm's joint angles, quantised to `angle_resolution_rad`.
        joint_velocities_rad_per_s: its joint rates, quantised to `velocity_resolution_rad_per_s`.
    """
    nq, n = arm.num_positions, arm.num_joints
    state = MakeVectorVariable(nq + arm.num_velocities, "plant_state")
    angles = quantized_expressions(state[np.asarray(arm.q)], angle_resolution_rad)
    rates = quantized_expressions(state[nq + np.asarray(arm.v)], velocity_resolution_rad_per_s)
    readings = SymbolicVectorSystem(input=state, output=[*angles, *rates])
    return symbolic_hardware(readings, "readings", "plant_state", {"joint_angles_rad": n, "joint_velocities_rad_per_s": n}, "encoders")
