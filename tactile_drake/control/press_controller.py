"""The `press` task's controller: approach an object with the forearm, then hold a set force."""

import numpy as np

from tactile_drake.arms.description import MotorLoopGains
from tactile_drake.arms.elastic import ElasticArm
from tactile_drake.control.motor_loop_controller import MotorLoopController
from tactile_drake.control.motor_loops import press_reference_rate

APPROACH, PRESS, FAULT = 0, 1, 2
STAGE_NAMES = ("approach", "press", "fault")


def smooth_start(time_s, ramp_s):
    """0 -> 1 over `ramp_s` as (1 - cos)/2: the approach accelerates without a jerk that the
    torque sensors would read as a contact."""
    return 0.5 * (1.0 - np.cos(np.pi * min(time_s / ramp_s, 1.0))) if ramp_s > 0 else 1.0


class PressController(MotorLoopController):
    """Moves the arm's motor references at a constant joint velocity until the external torque at
    the pressing joint (from an observer) opposes the motion by more than a threshold, then
    regulates it to the set force times the nominal contact lever (the force's distance from the
    elbow along the forearm, a commanded value). The motor loops add the model gravity torque as
    feed-forward. It sees encoder angles and the observer's estimates only. When the fault
    monitor's flag rises it stops (stage fault): the motors held where they are then, the loop's
    stiffness cut to its gains' safe_stop_stiffness_ratio of its own (`safe_hold_torque_nm`).

    Input ports:
        motor_angles_rad, motor_velocities_rad_per_s: from the encoders.
        external_torque_nm: the environment's push on the links, from an observer.
        model_gravity_torque_nm: the model gravity torque at the estimated link angles.
        fault: the fault monitor's flag (1: a sensor has failed).
    Output ports:
        motor_torque_command_nm: for the motor drive.
        stage: 0 approach, 1 press, 2 fault (STAGE_NAMES).
        motor_reference_rad: the motor position references.

    Args:
        arm: the arm.
        start_angles_rad: the motor references at t = 0.
        approach_velocity_rad_per_s: the references' velocity during the approach.
        press_joint: index of the joint that presses (3, the elbow, for the Tsetserukou arm).
        force_setpoint_n, contact_lever_m: the set force and where on the forearm it acts.
        contact_threshold_nm: the external torque that ends the approach.
        hold_torque_nm: the command until the first sample (the start pose's gravity torque).
        gains: the position and force loops; None takes the arm's default gains.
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
        hold_torque_nm,
        gains: MotorLoopGains | None = None,
        period_s: float = 0.001,
        ramp_s: float = 0.5,
    ):
        super().__init__()
        n = arm.num_joints
        self._velocity = np.asarray(approach_velocity_rad_per_s, dtype=float)
        self._joint = press_joint
        self._direction = float(np.sign(self._velocity[press_joint]) or 1.0)
        self._setpoint_nm = force_setpoint_n * contact_lever_m
        self._threshold_nm = contact_threshold_nm
        self._gains = gains or arm.description.default_gains
        self._period_s = period_s
        self._ramp_s = ramp_s
        self._angles_port = self.DeclareVectorInputPort("motor_angles_rad", n)
        self._rates_port = self.DeclareVectorInputPort("motor_velocities_rad_per_s", n)
        self._external_port = self.DeclareVectorInputPort("external_torque_nm", n)
        self._gravity_port = self.DeclareVectorInputPort("model_gravity_torque_nm", n)
        self._fault_port = self.DeclareVectorInputPort("fault", 1)
        self._declare_blocks(
            {"reference": n, "stage": 1, "command": n},
            initial={"reference": start_angles_rad, "stage": APPROACH, "command": hold_torque_nm},
            outputs={"motor_torque_command_nm": "command", "stage": "stage", "motor_reference_rad": "reference"},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def _update(self, context, discrete_state):
        if context.get_time() == 0.0:
            return  # the observers take their first sample now: hold until the next
        j, T = self._joint, self._period_s
        x = self._read_blocks(context)
        reference, stage = x["reference"], int(x["stage"][0])
        angles = self._angles_port.Eval(context)
        if stage == FAULT or self._fault_port.Eval(context)[0]:
            hold = reference if stage == FAULT else angles
            stiffness = self._gains.safe_stop_stiffness_ratio * self._gains.motor_stiffness_nm_per_rad
            command = self._safe_hold_command(context, hold, angles, stiffness, self._gravity_port.Eval(context))
            self._write_blocks(discrete_state, {"reference": hold, "stage": FAULT, "command": command})
            return
        # The object resists the motion: its push on the link opposes the direction of motion.
        resistance = -self._direction * self._external_port.Eval(context)[j]
        if stage == APPROACH:
            if resistance > self._threshold_nm:
                stage = PRESS
            else:
                reference = reference + smooth_start(context.get_time(), self._ramp_s) * self._velocity * T
        if stage == PRESS:
            reference[j] += T * press_reference_rate(
                resistance,
                self._setpoint_nm,
                self._direction,
                self._gains.force_gain_rad_per_nm_s,
                self._gains.max_press_rate_rad_per_s,
            )
        command = self._motor_command(context, reference, self._gravity_port.Eval(context), angles)
        self._write_blocks(discrete_state, {"reference": reference, "stage": stage, "command": command})
