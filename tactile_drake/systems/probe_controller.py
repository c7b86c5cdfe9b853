"""The `stiffness_probe` task's controller: constant joint velocity into the object (seed 000
Fig. 3, high-gain position control), stopping once the estimate is made."""

import numpy as np

from tactile_drake.arms import ElasticArm
from tactile_drake.systems.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.systems.press_controller import TSETSERUKOU_PRESS_GAINS, PressGains, motor_pd_torque_nm, smooth_start


class ProbeController(DiscreteBlocksSystem):
    """Drives the motor references at constant joint velocities (after a smooth start) until the
    contact estimator reports its estimate, or the external torque of any joint passes a safety
    limit; then holds them. The motor loops add the model gravity torque as feed-forward.

    Input ports:
        motor_angles_rad, motor_velocities_rad_per_s: from the encoders.
        external_torque_nm, model_gravity_torque_nm: from the gravity observer.
        estimate_done: 1 once the contact estimator is done.
    Output ports:
        motor_torque_command_nm: for the motor drive.
        motor_reference_rad: the references.
    """

    def __init__(
        self,
        arm: ElasticArm,
        start_angles_rad,
        velocity_rad_per_s,
        hold_torque_nm,
        safety_torque_nm,
        gains: PressGains = TSETSERUKOU_PRESS_GAINS,
        period_s: float = 0.001,
        ramp_s: float = 0.5,
    ):
        super().__init__()
        n = arm.num_joints
        self._velocity = np.asarray(velocity_rad_per_s, dtype=float)
        self._safety = np.asarray(safety_torque_nm, dtype=float)
        self._gains = gains
        self._period_s = period_s
        self._ramp_s = ramp_s
        self._angles_port = self.DeclareVectorInputPort("motor_angles_rad", n)
        self._rates_port = self.DeclareVectorInputPort("motor_velocities_rad_per_s", n)
        self._external_port = self.DeclareVectorInputPort("external_torque_nm", n)
        self._gravity_port = self.DeclareVectorInputPort("model_gravity_torque_nm", n)
        self._done_port = self.DeclareVectorInputPort("estimate_done", 1)
        self._declare_blocks(
            {"reference": n, "moving": 1, "command": n},
            initial={"reference": start_angles_rad, "moving": 1.0, "command": hold_torque_nm},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self._declare_block_output("motor_torque_command_nm", "command")
        self._declare_block_output("motor_reference_rad", "reference")

    def _update(self, context, discrete_state):
        if context.get_time() == 0.0:
            return  # the observers take their first sample now: hold until the next
        x = self._read_blocks(context)
        moving = bool(x["moving"][0])
        if moving and (self._done_port.Eval(context)[0] or np.any(np.abs(self._external_port.Eval(context)) > self._safety)):
            moving = False
        reference = x["reference"]
        if moving:
            reference = reference + smooth_start(context.get_time(), self._ramp_s) * self._velocity * self._period_s
        command = motor_pd_torque_nm(
            reference,
            self._angles_port.Eval(context),
            self._rates_port.Eval(context),
            self._gains.motor_stiffness_nm_per_rad,
            self._gains.motor_damping_nm_s_per_rad,
            self._gravity_port.Eval(context),
        )
        self._write_blocks(discrete_state, {"reference": reference, "moving": float(moving), "command": command})
