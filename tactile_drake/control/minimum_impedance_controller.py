"""The WAM's controllers: minimum impedance (seed 001 eq. 3.6) and, for comparison, joint PD with
gravity compensation. The shoulder roll is held by the plant's own stiff PD (wam_station)."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from tactile_drake.arms.wam import ACTIVE_JOINTS
from tactile_drake.base.array_cache import declare_array_cache
from tactile_drake.control.minimum_impedance_law import ImpedanceGains, joint_reference, torque_components_nm

# The order of the components in the `torque_components_nm` output, three joints each.
COMPONENTS = ("gravity", "friction", "dynamics", "pd")


class MinimumImpedanceController(LeafSystem):
    """Minimum impedance control of the WAM's tip (seed 001 eq. 3.6 with the arm's own inertia:
    `tactile_drake.control.minimum_impedance_law`) on a model of the arm and its friction, from the encoders
    alone. Its roll torque is zero: the plant's PD holds the roll.

    Input ports:
        joint_angles_rad: the encoders' four angles (base yaw, pitch, roll, elbow).
        joint_velocities_rad_per_s: their rates.
    Output ports:
        actuation_nm: the four joint torques (N m).
        torque_components_nm: gravity, friction, dynamics and PD terms of the three controlled
            joints (`COMPONENTS`, 12 values, N m): the seed's Fig. 4.
    """

    def __init__(self, model, friction, gains: ImpedanceGains, target):
        super().__init__()
        self._model, self._friction, self._gains, self._target = model, friction, gains, target
        self._angles = self.DeclareVectorInputPort("joint_angles_rad", 4)
        self._rates = self.DeclareVectorInputPort("joint_velocities_rad_per_s", 4)
        size = 3 * len(COMPONENTS)
        self._components = declare_array_cache(self, "components", size, self._calc_components, [self.all_input_ports_ticket(), self.time_ticket()])
        self.DeclareVectorOutputPort("actuation_nm", 4, self._calc_actuation, {self._components.ticket()})
        self.DeclareVectorOutputPort("torque_components_nm", size, self._calc_component_output, {self._components.ticket()})

    def _calc_components(self, context, value):
        q, qd = self._angles.Eval(context), self._rates.Eval(context)
        X_o, Xd_o, Xdd_o = self._target(context.get_time())
        parts = torque_components_nm(self._model, self._friction, self._gains, q[ACTIVE_JOINTS], qd[ACTIVE_JOINTS], X_o, Xd_o, Xdd_o)
        value.set_value(np.concatenate([parts[name] for name in COMPONENTS]))

    def _calc_component_output(self, context, output):
        output.SetFromVector(self._components.Eval(context))

    def _calc_actuation(self, context, output):
        torque = np.zeros(4)
        torque[ACTIVE_JOINTS] = self._components.Eval(context).reshape(len(COMPONENTS), 3).sum(axis=0)
        output.SetFromVector(torque)


class JointReference(LeafSystem):
    """A joint-space reference for the stiff controllers a Drake user would pick, and for the
    identification's excitation: `reference(t)` gives (q_d, qd_d, qdd_d) of the three controlled
    joints; the roll's reference is zero.

    Output ports:
        desired_state: [q_d; qd_d] of the four joints (rad, rad/s).
        desired_acceleration: qdd_d (rad/s^2).
    """

    def __init__(self, reference):
        super().__init__()
        self._reference = reference
        self._cache = declare_array_cache(self, "reference", 12, self._calc, [self.time_ticket()])
        self.DeclareVectorOutputPort("desired_state", 8, lambda c, out: out.SetFromVector(self._cache.Eval(c)[:8]), {self._cache.ticket()})
        self.DeclareVectorOutputPort("desired_acceleration", 4, lambda c, out: out.SetFromVector(self._cache.Eval(c)[8:]), {self._cache.ticket()})

    def _calc(self, context, value):
        q_d, qd_d, qdd_d = self._reference(context.get_time())
        out = np.zeros(12)
        out[ACTIVE_JOINTS], out[4 + ACTIVE_JOINTS], out[8 + ACTIVE_JOINTS] = q_d, qd_d, qdd_d
        value.set_value(out)


def task_space_reference(target, geometry, start_angles_rad):
    """A `JointReference` function: the task-space `target`'s joint reference by inverse
    kinematics, on the elbow's branch of the start."""
    start = np.asarray(start_angles_rad, float)
    return lambda t: joint_reference(start, *target(t), geometry)


class JointPdGravity(LeafSystem):
    """Joint PD with gravity compensation on the model: tau = Kp (q_d - q) + Kd (qd_d - qd) + G(q)
    on the three controlled joints (the roll's torque zero: the plant's PD holds it).

    Input ports:
        joint_angles_rad, joint_velocities_rad_per_s: the encoders (4 each).
        desired_state: [q_d; qd_d] (8).
    Output ports:
        actuation_nm: the four joint torques (N m).
    """

    def __init__(self, model, stiffness_nm_per_rad, damping_nm_s_per_rad):
        super().__init__()
        self._model = model
        self._kp, self._kd = np.asarray(stiffness_nm_per_rad, float), np.asarray(damping_nm_s_per_rad, float)
        self._angles = self.DeclareVectorInputPort("joint_angles_rad", 4)
        self._rates = self.DeclareVectorInputPort("joint_velocities_rad_per_s", 4)
        self._desired = self.DeclareVectorInputPort("desired_state", 8)
        self.DeclareVectorOutputPort("actuation_nm", 4, self._calc, {self.all_input_ports_ticket()})

    def _calc(self, context, output):
        q, qd, desired = self._angles.Eval(context), self._rates.Eval(context), self._desired.Eval(context)
        torque = np.zeros(4)
        a = ACTIVE_JOINTS
        torque[a] = self._kp * (desired[a] - q[a]) + self._kd * (desired[4 + a] - qd[a]) + self._model.gravity_nm(q[a])
        output.SetFromVector(torque)
