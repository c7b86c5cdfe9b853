"""The `stiffness_probe` task's controller: constant joint velocity into the object (seed 000
Fig. 3, high-gain position control), stopping once the estimate is made."""

import functools

import numpy as np

from tactile_drake.arms.description import MotorLoopGains
from tactile_drake.arms.elastic import ElasticArm
from tactile_drake.control.contour_following import along_surface_rate, contact_normal_in_joint_space
from tactile_drake.control.motor_loop_controller import MotorLoopController
from tactile_drake.control.motor_loops import press_reference_rate
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.contact_estimation import ESTIMATE

APPROACH, SLIDE, HOLD, FAULT = 0, 1, 2, 3
# The slide's push counts as steady once it has stayed within this fraction of its set torque
# for STEADY_DWELL_S: while it still settles, the forearm turns partly about the elbow and the
# lines' meeting moves toward it (by 1-2 cm at 10 % of the turn).
STEADY_FRACTION = 0.1
STEADY_DWELL_S = 0.5


def constant_velocity_reference(time_s, start_rad, velocity_rad_per_s, ramp_s):
    """Motor references that start at rest and reach `velocity` after a (1 - cos)/2 ramp:
    the integral of smooth_start(t) * velocity."""
    start, velocity = np.asarray(start_rad), np.asarray(velocity_rad_per_s)
    if ramp_s > 0 and time_s < ramp_s:
        travelled = 0.5 * (time_s - ramp_s / np.pi * np.sin(np.pi * time_s / ramp_s))
    else:
        travelled = time_s - 0.5 * ramp_s
    return start + velocity * travelled


def sinusoid_reference(time_s, start_rad, amplitude_rad, period_s):
    """Motor references swinging as start + A e(t) sin(2 pi t / P), with e rising as
    (1 - cos(pi t / P)) / 2 over the first period: a sine that eases in without a jump in
    acceleration; then peak speed A 2 pi / P and peak acceleration A (2 pi / P)^2."""
    start, amplitude = np.asarray(start_rad), np.asarray(amplitude_rad)
    ease = 0.5 * (1.0 - np.cos(np.pi * min(time_s / period_s, 1.0)))
    return start + amplitude * ease * np.sin(2.0 * np.pi * time_s / period_s)


class ProbeController(MotorLoopController):
    """Drives the motor references along a given motion (constant joint velocities after a
    smooth start, for the probe) until the contact estimator reports its estimate, or the
    external torque of any joint passes a safety limit; then holds them. The motor loops add the
    model gravity torque as feed-forward. When the fault monitor's flag rises it stops (phase
    fault): the motors held where they are then, the loop's stiffness cut to
    its gains' safe_stop_stiffness_ratio of its own (`safe_hold_torque_nm`).

    Input ports:
        motor_angles_rad, motor_velocities_rad_per_s: from the encoders.
        external_torque_nm, model_gravity_torque_nm: from the gravity observer.
        estimate: the contact estimator's ESTIMATE vector (its done flag ends the
            approach).
        contact_distance_m: the estimator's running P_C (for the slide's force loop).
        link_angles_rad: the observer's link angles; push_direction: the estimator's direction
            of the contact force on the arm (for the slide's motion along the object).
        fault: the fault monitor's flag (1: a sensor has failed).
    Output ports:
        motor_torque_command_nm: for the motor drive.
        motor_reference_rad: the references.
        phase: 0 approach, 1 slide, 2 hold, 3 fault.
        sliding: 1 in the slide phase once the pressing joint's torque has held within
            STEADY_FRACTION of its set value for STEADY_DWELL_S.

    Args:
        start_angles_rad, velocity_rad_per_s: the constant-velocity motion (after `ramp_s`).
        reference: instead, any motion: a function of time (s) giving motor references (rad).
        hold_torque_nm: the command until the first sample (the start pose's gravity torque).
        safety_torque_nm: per joint, the external torque that stops the motion.
        slide_velocity_rad_per_s: after the estimate, move on at these joint velocities, less
            their part that would press the contact in or lift it off (`along_surface_rate`
            with g = J_c^T n at the estimated contact, over the moving and the pressing
            joints), while the pressing joint trims the force to `slide_force_n` (seed 000
            III-C: the forearm rolls along the object); None holds still.
        press_joint: the joint that presses (for the slide's force loop); None takes the arm's
            (`ArmDescription.pressing_joint`, the elbow).
        arm_model: the model of the arm to evaluate (the station's shared one); None makes one.
    """

    def __init__(
        self,
        arm: ElasticArm,
        start_angles_rad,
        velocity_rad_per_s,
        hold_torque_nm,
        safety_torque_nm,
        gains: MotorLoopGains | None = None,
        arm_model: ArmModel | None = None,
        period_s: float = 0.001,
        ramp_s: float = 0.5,
        reference=None,
        slide_velocity_rad_per_s=None,
        slide_force_n: float = 2.0,
        press_joint: int | None = None,
    ):
        super().__init__()
        n = arm.num_joints
        press_joint = arm.description.pressing_joint if press_joint is None else press_joint
        self._reference = reference or functools.partial(
            constant_velocity_reference, start_rad=np.asarray(start_angles_rad, dtype=float),
            velocity_rad_per_s=np.asarray(velocity_rad_per_s, dtype=float), ramp_s=ramp_s,
        )
        self._safety = np.asarray(safety_torque_nm, dtype=float)
        self._slide = None if slide_velocity_rad_per_s is None else np.asarray(slide_velocity_rad_per_s, dtype=float)
        self._slide_force_n = slide_force_n
        # The joints whose rates the slide moves along the object: the sliding and the pressing.
        self._slide_joints = None
        if self._slide is not None:
            self._slide_joints = (self._slide != 0.0).astype(float)
            self._slide_joints[press_joint] = 1.0
        self._model = arm_model or ArmModel(arm.name)
        self._joint = press_joint
        self._direction = float(np.sign(np.asarray(velocity_rad_per_s)[press_joint]) or 1.0)
        self._gains = gains or arm.description.default_gains
        self._period_s = period_s
        self._angles_port = self.DeclareVectorInputPort("motor_angles_rad", n)
        self._rates_port = self.DeclareVectorInputPort("motor_velocities_rad_per_s", n)
        self._external_port = self.DeclareVectorInputPort("external_torque_nm", n)
        self._gravity_port = self.DeclareVectorInputPort("model_gravity_torque_nm", n)
        self._estimate_port = self.DeclareVectorInputPort("estimate", ESTIMATE.size)
        self._distance_port = self.DeclareVectorInputPort("contact_distance_m", 1)
        self._link_port = self.DeclareVectorInputPort("link_angles_rad", n)
        self._push_port = self.DeclareVectorInputPort("push_direction", 3)
        self._fault_port = self.DeclareVectorInputPort("fault", 1)
        self._declare_blocks(
            {"reference": n, "phase": 1, "command": n, "steady": 1, "band_since": 1},
            initial={"reference": self._reference(0.0), "phase": APPROACH, "command": hold_torque_nm, "steady": 0.0, "band_since": -1.0},
            outputs={"motor_torque_command_nm": "command", "motor_reference_rad": "reference", "phase": "phase"},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort("sliding", 1, self._calc_sliding, {self.xd_ticket()})

    def _calc_sliding(self, context, output):
        output.SetFromVector(self._read_blocks(context)["steady"])

    def _slide_rate(self, link_angles_rad, distance_m, push_direction):
        """The slide's joint rates along the object at the estimated contact."""
        _, J = self._model.forearm_point_jacobian(link_angles_rad, distance_m)
        return along_surface_rate(self._slide, contact_normal_in_joint_space(J, push_direction) * self._slide_joints)

    def _update(self, context, discrete_state):
        if context.get_time() == 0.0:
            return  # the observers take their first sample now: hold until the next
        x = self._read_blocks(context)
        phase = int(x["phase"][0])
        if phase == FAULT or self._fault_port.Eval(context)[0]:
            self._safe_stop(context, discrete_state, x, phase)
            return
        external = self._external_port.Eval(context)
        if np.any(np.abs(external) > self._safety):
            phase = HOLD
        elif phase == APPROACH and self._estimate_port.Eval(context)[ESTIMATE["done"]]:
            phase = HOLD if self._slide is None else SLIDE
        reference, band_since = x["reference"], -1.0
        if phase == APPROACH:
            reference = self._reference(context.get_time())
        elif phase == SLIDE:
            j, T, g = self._joint, self._period_s, self._gains
            resisting = -self._direction * external[j]
            distance = self._distance_port.Eval(context)[0]
            setpoint = self._slide_force_n * distance
            reference = reference + T * self._slide_rate(self._link_port.Eval(context), distance, self._push_port.Eval(context))
            reference[j] += T * press_reference_rate(
                resisting, setpoint, self._direction, g.force_gain_rad_per_nm_s, g.max_press_rate_rad_per_s
            )
            if abs(resisting - setpoint) <= STEADY_FRACTION * setpoint:
                band_since = x["band_since"][0] if x["band_since"][0] >= 0 else context.get_time()
        command = self._motor_command(context, reference, self._gravity_port.Eval(context))
        steady = float(0.0 <= band_since <= context.get_time() - STEADY_DWELL_S)
        self._write_blocks(
            discrete_state, {"reference": reference, "phase": float(phase), "command": command, "steady": steady, "band_since": band_since}
        )

    def _safe_stop(self, context, discrete_state, x, phase):
        """The motors held where they were at the first faulty tick, softly (`safe_hold_torque_nm`)."""
        angles = self._angles_port.Eval(context)
        hold = x["reference"] if phase == FAULT else angles
        stiffness = self._gains.safe_stop_stiffness_ratio * self._gains.motor_stiffness_nm_per_rad
        command = self._safe_hold_command(context, hold, angles, stiffness, self._gravity_port.Eval(context))
        self._write_blocks(discrete_state, {"reference": hold, "phase": float(FAULT), "command": command, "steady": 0.0, "band_since": -1.0})
