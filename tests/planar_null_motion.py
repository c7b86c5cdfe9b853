"""What the planar arms' null motion truly was, for the extended impedance tests: from the plant's
own logged state (the truth), the null velocity x_N' = J_N q' (J_N of the null basis weighted by
H, at the true angles and rates) and the manipulability sqrt(det(J J^T))."""

import numpy as np

from tactile_drake.control.redundancy import manipulability, null_jacobian, null_space_basis
from tactile_drake.control.rigid_arm_model import PlanarArmModel


def true_null_motion(run, start_s: float, end_s: float, every: int = 10):
    """(the logged rows used, x_N' (rows, r) rad/s, manipulability (rows,) m^2) over
    [start_s, end_s], every `every`-th logged sample."""
    station, log = run.station, run.log
    t = log["time_s"]
    rows = np.flatnonzero((t > start_s) & (t < end_s))[::every]
    model, arm = PlanarArmModel(station.arm.name), station.arm
    actual, manipulabilities = [], []
    for row in rows:
        q, v = log["plant_state"][row, arm.q], log["plant_state"][row, station.plant.num_positions() + arm.v]
        terms = model.terms(q, v)
        actual.append(null_jacobian(null_space_basis(terms.J), terms.H) @ v)
        manipulabilities.append(manipulability(terms.J))
    return rows, np.array(actual), np.array(manipulabilities)
