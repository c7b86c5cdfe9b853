"""Coulomb friction with stiction in the plant's joints (physics, not control)."""

import numpy as np
from pydrake import symbolic
from pydrake.symbolic import MakeVectorVariable
from pydrake.systems.primitives import SymbolicVectorSystem

from tactile_drake.hardware.hardware_diagram import HardwareDiagram, symbolic_hardware


def bristle_step_expressions(z, qd, time_step_s: float, coulomb_nm, bristle_stiffness_nm_per_rad, bristle_damping_nm_s_per_rad):
    """`friction.bristle_step` then `friction.stick_slip_torque_nm` as symbolic expressions of the
    bristle deflections `z` (rad) and the joints' rates `qd` (rad/s), the same operations:
    returns (the new deflections, the friction torques)."""
    z_next, torque = [], []
    for z_i, qd_i, S, k, d in zip(z, qd, coulomb_nm, bristle_stiffness_nm_per_rad, bristle_damping_nm_s_per_rad):
        limit = float(S) / float(k)
        moved = z_i + time_step_s * qd_i
        slipping = abs(moved) >= limit
        clipped = symbolic.min(symbolic.max(moved, -limit), limit)
        z_next.append(clipped)
        torque.append(-float(k) * clipped - symbolic.if_then_else(slipping, symbolic.Expression(0.0), float(d) * qd_i))
    return z_next, torque


def joint_stiction(num_positions: int, velocity_indices, coulomb_nm, time_step_s: float,
                   bristle_stiffness_nm_per_rad=1000.0, bristle_damping_nm_s_per_rad=5.0,
                   num_velocities: int | None = None) -> HardwareDiagram:
    """Coulomb friction with real stiction on some joints of a plant, by the elastoplastic
    (bristle) law of `tactile_drake.hardware.friction`: a stiff spring in series with a slip element that
    gives way at the Coulomb level S. Under an applied torque below S a joint deflects by at most
    S / bristle stiffness and then holds: it does not creep. Sliding, the torque is S sign(qd).
    Viscous friction is the joints' own damping, which SAP applies implicitly.

    Drake's joints have viscous damping only, so this adds the rest as an applied
    generalized force. It is explicit in the plant's step: the bristle is a spring of stiffness k
    on an inertia I, stable while h sqrt(k/I) < 2. The WAM's (`wam_station`): k = 5000 N m/rad at
    the base and shoulder (I >= 0.47 kg m^2) and 1000 at the elbow (I >= 0.1), so h sqrt(k/I) <=
    0.1 at h = 1 ms, and the presliding give S/k is 0.2-0.6 mrad (tests/test_minimum_impedance.py
    holds a joint under 0.9 S for seconds and checks it neither creeps nor rings).

    Input ports:
        plant_state: the plant's [q; v] (rad, rad/s).
    A discrete SymbolicVectorSystem (C++), its state the bristles' deflections: one step of
    `bristle_step` and `stick_slip_torque_nm` (`bristle_step_expressions`) at each plant step.

    Output ports:
        generalized_force_nm: the friction torque on each of the plant's velocities (0 where a
            joint has no stiction).
        bristle_rad: the bristles' deflections before the step (rad).
    """
    nv = num_positions if num_velocities is None else num_velocities
    index = np.asarray(velocity_indices)
    n = len(index)
    S = np.asarray(coulomb_nm, dtype=float)
    k = np.broadcast_to(np.asarray(bristle_stiffness_nm_per_rad, float), (n,))
    d = np.broadcast_to(np.asarray(bristle_damping_nm_s_per_rad, float), (n,))
    state, z = MakeVectorVariable(num_positions + nv, "plant_state"), MakeVectorVariable(n, "bristle_rad")
    z_next, torque = bristle_step_expressions(z, state[num_positions + index], time_step_s, S, k, d)
    force = [symbolic.Expression(0.0)] * nv
    for i, j in enumerate(index):
        force[int(j)] = torque[i]
    # The update and the output share one step's arithmetic, as the plant reads the force at the
    # step that the update then takes: z_next from the same z and rates.
    step = SymbolicVectorSystem(state=z, input=state, dynamics=z_next, output=[*force, *z], time_period=time_step_s)
    return symbolic_hardware(step, "bristles", "plant_state", {"generalized_force_nm": nv, "bristle_rad": n}, "joint_stiction")
