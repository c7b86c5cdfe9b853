"""The `press` task's controller: approach an object with the forearm, then hold a set force."""

import dataclasses

import numpy as np
from pydrake.systems.framework import LeafSystem

from tactile_drake.arms import ElasticArm
from tactile_drake.gravity_model import GravityModel

APPROACH, PRESS = 0, 1


@dataclasses.dataclass(frozen=True)
class PressGains:
    motor_stiffness_nm_per_rad: np.ndarray  # motor-side position loop, per joint
    motor_damping_nm_s_per_rad: np.ndarray
    force_gain_rad_per_nm_s: float = 0.3  # reference rate per newton-metre of torque error
    max_press_rate_rad_per_s: float = 0.2


TSETSERUKOU_PRESS_GAINS = PressGains(
    motor_stiffness_nm_per_rad=np.array([600.0, 600.0, 300.0, 300.0]),
    motor_damping_nm_s_per_rad=np.array([4.8, 4.8, 1.7, 1.7]),
)


def link_angles_from_spring(motor_angles_rad, measured_torque_nm, stiffness_nm_per_rad):
    """theta_l = theta_m - tau / k_s: the link angle behind the spring member."""
    return np.asarray(motor_angles_rad) - np.asarray(measured_torque_nm) / stiffness_nm_per_rad


def motor_pd_torque_nm(reference, angle, rate, stiffness, damping, feedforward):
    """The motor position loop: K (ref - theta_m) - D omega_m + feed-forward."""
    return stiffness * (reference - angle) - damping * rate + feedforward


def smooth_start(time_s, ramp_s):
    """0 -> 1 over `ramp_s` as (1 - cos)/2: the approach accelerates without a jerk that the
    torque sensors would read as a contact."""
    return 0.5 * (1.0 - np.cos(np.pi * min(time_s / ramp_s, 1.0))) if ramp_s > 0 else 1.0


def press_reference_rate(resistance_nm, setpoint_nm, direction, gain, max_rate):
    """How fast the pressing joint's reference moves on: toward the object while the object
    resists less than the set torque, back while it resists more, `max_rate` at most."""
    return direction * np.clip(gain * (setpoint_nm - resistance_nm), -max_rate, max_rate)


class PressController(LeafSystem):
    """Moves the arm's motor references at a constant joint velocity until the external torque at
    the pressing joint crosses a threshold, then regulates that torque to the set force times the
    nominal contact lever (the force's distance from the elbow along the forearm, a commanded
    value). The external torque is the measured torque less the model gravity torque at the link
    angles behind the springs, less its value at rest at t = 0 (a tare, as a real arm zeroes its
    sensors before it moves); it uses only encoder angles and measured torques.

    Input ports:
        motor_angles_rad, motor_velocities_rad_per_s: from the encoders.
        measured_torque_nm: from the torque sensors.
    Output ports:
        motor_torque_command_nm: for the motor drive.
        stage: 0 approach, 1 press.
        external_torque_nm: measured torque less model gravity torque, per joint.

    Args:
        arm: the arm.
        start_angles_rad: the motor references at t = 0.
        approach_velocity_rad_per_s: the references' velocity during the approach.
        press_joint: index of the joint that presses (3, the elbow, for the Tsetserukou arm).
        force_setpoint_n, contact_lever_m: the set force and where on the forearm it acts.
        contact_threshold_nm: the external torque that ends the approach.
        gains: the position and force loops.
        period_s: the control period.
        ramp_s: the approach velocity rises smoothly from zero over this time.
    """

    def __init__(
        self,
        arm: ElasticArm,
        start_angles_rad,
        approach_velocity_rad_per_s,
        press_joint: int,
        force_setpoint_n: float,
        contact_lever_m: float,
        contact_threshold_nm: float,
        gains: PressGains = TSETSERUKOU_PRESS_GAINS,
        period_s: float = 0.001,
        ramp_s: float = 0.5,
    ):
        super().__init__()
        n = arm.num_joints
        self._k_s = arm.params.spring_stiffness_nm_per_rad
        self._gravity = GravityModel(arm.name)
        self._start = np.asarray(start_angles_rad, dtype=float)
        self._velocity = np.asarray(approach_velocity_rad_per_s, dtype=float)
        self._joint = press_joint
        self._direction = float(np.sign(self._velocity[press_joint]) or 1.0)
        self._setpoint_nm = force_setpoint_n * contact_lever_m
        self._threshold_nm = contact_threshold_nm
        self._gains = gains
        self._period_s = period_s
        self._ramp_s = ramp_s
        self._angles_port = self.DeclareVectorInputPort("motor_angles_rad", n)
        self._rates_port = self.DeclareVectorInputPort("motor_velocities_rad_per_s", n)
        self._torque_port = self.DeclareVectorInputPort("measured_torque_nm", n)
        # Discrete state: [references (n), stage (1), command (n), external torque (n), tare (n),
        # tared (1)]. Until the first sample the command holds the start pose against gravity.
        self._n = n
        link_start = self._start - self._gravity.torque_nm(self._start) / self._k_s
        hold = self._gravity.torque_nm(link_start)
        self._state = self.DeclareDiscreteState(
            np.concatenate([self._start, [APPROACH], hold, np.zeros(2 * n), [0.0]])
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort(
            "motor_torque_command_nm", n, self._calc_command, {self.xd_ticket()}
        )
        self.DeclareVectorOutputPort("stage", 1, self._calc_stage, {self.xd_ticket()})
        self.DeclareVectorOutputPort(
            "external_torque_nm", n, self._calc_external, {self.xd_ticket()}
        )

    def _update(self, context, discrete_state):
        n, j = self._n, self._joint
        t = context.get_time()
        x = context.get_discrete_state_vector().value()
        reference, stage = x[:n].copy(), int(x[n])
        angles = self._angles_port.Eval(context)
        rates = self._rates_port.Eval(context)
        torque = self._torque_port.Eval(context)
        gravity = self._gravity.torque_nm(link_angles_from_spring(angles, torque, self._k_s))
        # The first sample tares the external torque: the sensors' offset from the model at rest.
        initializing = x[4 * n + 1] == 0.0
        tare = torque - gravity if initializing else x[3 * n + 1 : 4 * n + 1]
        external = torque - gravity - tare
        # tau_s = tau_gravity - tau_contact at rest, so an object resisting the motion shows as
        # external torque along the direction of motion.
        resistance = self._direction * external[j]
        if initializing:
            pass
        elif stage == APPROACH:
            if resistance > self._threshold_nm:
                stage = PRESS
            else:
                reference += smooth_start(t, self._ramp_s) * self._velocity * self._period_s
        if stage == PRESS and not initializing:
            reference[j] += self._period_s * press_reference_rate(
                resistance,
                self._setpoint_nm,
                self._direction,
                self._gains.force_gain_rad_per_nm_s,
                self._gains.max_press_rate_rad_per_s,
            )
        command = motor_pd_torque_nm(
            reference,
            angles,
            rates,
            self._gains.motor_stiffness_nm_per_rad,
            self._gains.motor_damping_nm_s_per_rad,
            gravity,
        )
        discrete_state.get_mutable_vector().SetFromVector(
            np.concatenate([reference, [stage], command, external, tare, [1.0]])
        )

    def _calc_command(self, context, output):
        n = self._n
        output.SetFromVector(context.get_discrete_state_vector().value()[n + 1 : 2 * n + 1])

    def _calc_stage(self, context, output):
        output.SetFromVector([context.get_discrete_state_vector().value()[self._n]])

    def _calc_external(self, context, output):
        n = self._n
        output.SetFromVector(context.get_discrete_state_vector().value()[2 * n + 1 : 3 * n + 1])
