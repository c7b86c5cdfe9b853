"""The torque readings through their bench calibration curve, as one of Drake's C++ systems."""

import numpy as np
from pydrake.symbolic import MakeVectorVariable
from pydrake.systems.primitives import SymbolicVectorSystem


def torque_linearizer(full_scale_nm, coefficients) -> SymbolicVectorSystem:
    """A SymbolicVectorSystem (evaluated in C++, no state, direct feedthrough) that maps each
    joint's torque reading r to the load its bench calibration curve gives,
    tau = FS p(r / FS) (sensor_model.calibration_curve; `coefficients` one row per joint,
    highest power first).

    Input port (its only one): the torque readings, N m. Output port: the calibrated torques, N m.
    """
    full_scale = np.asarray(full_scale_nm, dtype=float)
    u = MakeVectorVariable(len(full_scale), "reading_nm")
    output = []
    for i, (fs, c) in enumerate(zip(full_scale, coefficients)):
        x = u[i] / fs
        value = 0.0 * x
        for a in c:  # Horner's rule
            value = value * x + float(a)
        output.append(fs * value)
    return SymbolicVectorSystem(input=u, output=output)
