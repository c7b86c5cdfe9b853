"""Coulomb friction with stiction in the plant's joints (physics, not control)."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from tactile_drake.base.array_cache import declare_array_cache
from tactile_drake.hardware.friction import bristle_step, stick_slip_torque_nm


class JointStiction(LeafSystem):
    """Coulomb friction with real stiction on some joints of a plant, by the elastoplastic
    (bristle) law of `tactile_drake.hardware.friction`: a stiff spring in series with a slip element that
    gives way at the Coulomb level S. Under an applied torque below S a joint deflects by at most
    S / bristle stiffness and then holds: it does not creep. Sliding, the torque is S sign(qd).
    Viscous friction is the joints' own damping, which SAP applies implicitly.

    Drake's joints have viscous damping only, so this system adds the rest as an applied
    generalized force. It is explicit in the plant's step: the bristle is a spring of stiffness k
    on an inertia I, stable while h sqrt(k/I) < 2. The WAM's (`wam_station`): k = 5000 N m/rad at
    the base and shoulder (I >= 0.47 kg m^2) and 1000 at the elbow (I >= 0.1), so h sqrt(k/I) <=
    0.1 at h = 1 ms, and the presliding give S/k is 0.2-0.6 mrad (tests/test_minimum_impedance.py
    holds a joint under 0.9 S for seconds and checks it neither creeps nor rings).

    Input ports:
        plant_state: the plant's [q; v] (rad, rad/s).
    Output ports:
        generalized_force_nm: the friction torque on each of the plant's velocities (0 where a
            joint has no stiction).
    """

    def __init__(self, num_positions: int, velocity_indices, coulomb_nm, time_step_s: float,
                 bristle_stiffness_nm_per_rad=1000.0, bristle_damping_nm_s_per_rad=5.0,
                 num_velocities: int | None = None):
        super().__init__()
        self._nq = num_positions
        self._nv = num_positions if num_velocities is None else num_velocities
        self._v_index = np.asarray(velocity_indices)
        n = len(self._v_index)
        self._S = np.asarray(coulomb_nm, dtype=float)
        self._h = time_step_s
        self._k = np.broadcast_to(np.asarray(bristle_stiffness_nm_per_rad, float), (n,)).copy()
        self._d = np.broadcast_to(np.asarray(bristle_damping_nm_s_per_rad, float), (n,)).copy()
        self._state_port = self.DeclareVectorInputPort("plant_state", self._nq + self._nv)
        self._bristle = self.DeclareDiscreteState(n)  # bristle deflection z, rad
        # One bristle step per plant step, shared by the output (which the plant reads) and the
        # update: [the new deflection z, the friction torque on the stiction joints].
        self._step = declare_array_cache(self, "step", 2 * n, self._calc_step, [self._state_port.ticket(), self.xd_ticket()])
        self.DeclarePeriodicDiscreteUpdateEvent(time_step_s, 0.0, self._update)
        self.DeclareVectorOutputPort("generalized_force_nm", self._nv, self._calc, {self._step.ticket()})
        self.DeclareStateOutputPort("bristle_rad", self._bristle)

    def _calc_step(self, context, value):
        v = self._state_port.Eval(context)[self._nq + self._v_index]
        z = context.get_discrete_state(self._bristle).value()
        z_next, slipping = bristle_step(z, v, self._h, self._S, self._k)
        value.set_value(np.concatenate([z_next, stick_slip_torque_nm(z_next, slipping, v, self._k, self._d)]))

    def _update(self, context, discrete_state):
        n = len(self._v_index)
        discrete_state.get_mutable_vector(self._bristle).SetFromVector(self._step.Eval(context)[:n])

    def _calc(self, context, output):
        n = len(self._v_index)
        force = np.zeros(self._nv)
        force[self._v_index] = self._step.Eval(context)[n:]
        output.SetFromVector(force)
