"""Joint impedance control of an elastic-joint arm (seed 000 section IV, eqs. 10-14)."""

import functools

import numpy as np

from tactile_drake.arms.description import MotorLoopGains
from tactile_drake.arms.elastic import ElasticArm
from tactile_drake.control.joint_impedance import discrete_critically_damped_impedance, impedance_step
from tactile_drake.control.motor_loop_controller import MotorLoopController


def motor_reference_for_link(link_reference_rad, gravity_torque_nm, spring_stiffness):
    """The motor angle that holds the link at its reference against gravity:
    theta_m = theta_l + tau_g / k_s. Only the model's gravity goes in: feeding the measured
    external torque back here would close a non-collocated link-position loop through the spring,
    which is unstable at these gains. Under an external torque the spring adds its own compliance
    1/k_s in series with the impedance's 1/K (2-4 % for K of 2-4 Nm/rad against k_s = 106)."""
    return np.asarray(link_reference_rad) + np.asarray(gravity_torque_nm) / spring_stiffness


class JointImpedanceController(MotorLoopController):
    """A critically damped impedance per joint, J dd(dtheta) + D d(dtheta) + K dtheta = tau_ext
    (eq. 10), discretised exactly (eqs. 12-14), turns the external torque into the compliant
    reference theta_c = theta_d + dtheta; a motor position loop (collocated) with gravity
    feed-forward tracks it through the spring. Stiffness can change while it runs (an input port); the
    damping follows as D = 2 sqrt(K J), so it stays critically damped.

    Once the fault monitor's flag rises, a sensor it reads may be the one that failed: it drops
    the external torque, holds the motors where they are then with the stiffness K of its input
    (the tracker's soft fault stiffness) and the gravity feed-forward (`safe_hold_torque_nm`).

    Input ports:
        desired_angles_rad: theta_d, the link angles wanted.
        stiffness_nm_per_rad: K per joint.
        external_torque_nm, model_gravity_torque_nm: from the gravity observer.
        motor_angles_rad, motor_velocities_rad_per_s: from the encoders.
        fault: the fault monitor's flag (1: a sensor has failed).
    Output ports:
        motor_torque_command_nm: for the motor drive.
        compliant_angles_rad: theta_c.
    """

    def __init__(self, arm: ElasticArm, inertia_kg_m2, hold_torque_nm, gains: MotorLoopGains | None = None, period_s: float = 0.001):
        super().__init__()
        n = arm.num_joints
        self._k_s = arm.params.spring_stiffness_nm_per_rad
        self._inertia_list = np.broadcast_to(np.asarray(inertia_kg_m2, dtype=float), (n,)).tolist()
        self._gains = gains or arm.description.default_gains
        self._period_s = period_s
        # A stiffness blend passes through many values: keep the latest few discretisations.
        self._matrices = functools.lru_cache(maxsize=64)(self._discretise)
        self._desired_port = self.DeclareVectorInputPort("desired_angles_rad", n)
        self._stiffness_port = self.DeclareVectorInputPort("stiffness_nm_per_rad", n)
        self._external_port = self.DeclareVectorInputPort("external_torque_nm", n)
        self._gravity_port = self.DeclareVectorInputPort("model_gravity_torque_nm", n)
        self._angles_port = self.DeclareVectorInputPort("motor_angles_rad", n)
        self._rates_port = self.DeclareVectorInputPort("motor_velocities_rad_per_s", n)
        self._fault_port = self.DeclareVectorInputPort("fault", 1)
        self._declare_blocks(
            {"deflection": n, "rate": n, "compliant": n, "command": n, "hold": n, "holding": 1},
            initial={"command": hold_torque_nm},
            outputs={"motor_torque_command_nm": "command", "compliant_angles_rad": "compliant"},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def _discretise(self, stiffness: float, inertia: float):
        """(A_d, B_d) as nested tuples of floats, for `impedance_step`."""
        A_d, B_d = discrete_critically_damped_impedance(stiffness, inertia, self._period_s)
        return tuple(map(tuple, A_d.tolist())), tuple(B_d.tolist())

    def _update(self, context, discrete_state):
        desired = self._desired_port.Eval(context)
        if context.get_time() == 0.0:
            self._write_blocks(discrete_state, {"compliant": desired})
            return  # the observers take their first sample now: hold until the next
        x = self._read_blocks(context)
        stiffness = self._stiffness_port.Eval(context)
        gravity = self._gravity_port.Eval(context)
        if self._fault_port.Eval(context)[0]:
            self._safe_stop(context, discrete_state, x, stiffness, gravity)
            return
        external = self._external_port.Eval(context)
        deflection, rate = x["deflection"], x["rate"]
        steps = [
            impedance_step(state, e, *self._matrices(k, j))
            for state, e, k, j in zip(zip(deflection.tolist(), rate.tolist()), external.tolist(), stiffness.tolist(), self._inertia_list)
        ]
        deflection, rate = np.array(steps).T
        compliant = desired + deflection
        motor_reference = motor_reference_for_link(compliant, gravity, self._k_s)
        command = self._motor_command(context, motor_reference, gravity)
        self._write_blocks(discrete_state, {"deflection": deflection, "rate": rate, "compliant": compliant, "command": command})

    def _safe_stop(self, context, discrete_state, x, stiffness, gravity):
        """The motors held where they were at the first faulty tick, softly (`safe_hold_torque_nm`)."""
        angles = self._angles_port.Eval(context)
        if not x["holding"][0]:
            x.update(hold=angles, holding=1.0)
        command = self._safe_hold_command(context, x["hold"], angles, stiffness, gravity)
        self._write_blocks(discrete_state, {"hold": x["hold"], "holding": x["holding"], "command": command})
