"""External joint torque from the gravity-torque reference (seed 000 section III-A)."""

import dataclasses

import numpy as np

from tactile_drake.base.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.contact_detection import hysteresis_flags, link_angles_from_spring, lowpass_gain, update_tare


@dataclasses.dataclass(frozen=True)
class DetectionParams:
    """Thresholds of contact detection; arrays have one entry per joint."""

    on_threshold_nm: np.ndarray  # |external torque| that raises a joint's contact flag
    off_ratio: float = 0.5  # the flag falls below off_ratio * on_threshold
    # |d tau / dt| that flags an impact, per joint: one full scale per second, six times the
    # filtered derivative's noise (sigma / sqrt(T tau_f) with sigma = 0.05 % FS, T = 1 ms).
    impact_rate_nm_per_s: np.ndarray = None
    rate_time_constant_s: float = 0.01  # low-pass of the torque derivative (sensor noise)


# Above the observer's largest error in 10 s of free motion at the probe example's speed
# (0.048, 0.026, 0.011, 0.017 Nm: the sensors' noise, their non-linearity as the gravity torque
# changes with the pose, and the inertial torques the reference leaves out); `tactile-drake
# bench observers` measures it.
TSETSERUKOU_DETECTION = DetectionParams(
    on_threshold_nm=np.array([0.06, 0.06, 0.02, 0.02]),
    impact_rate_nm_per_s=np.array([12.5, 10.5, 4.5, 4.5]),
)


def gravity_external_torque_nm(measured_torque_nm, gravity_torque_nm, tare_nm):
    """tau_ext = tau_g(theta) - (tau_measured - tare): the generalized force that something other
    than gravity exerts on the links, at rest (the spring carries tau_g - tau_ext)."""
    return gravity_torque_nm - (np.asarray(measured_torque_nm) - tare_nm)


class GravityObserver(DiscreteBlocksSystem):
    """Compares the measured joint torques with the model gravity torque (seed 000 eq. 1, from
    the model plant) to give the external torque; raises per-joint contact flags with hysteresis
    and an impact flag on the torque derivative (the seed's Fig. 5(f)). Valid when the arm moves
    slowly: inertial torques are not in its reference. The first 50 ms tare the sensors (their
    offset from the model at rest), as a real arm zeroes its sensors before it moves.

    Input ports:
        motor_angles_rad: the motor encoders.
        measured_torque_nm: the torque sensors.
    Output ports:
        external_torque_nm: tau_ext per joint (Nm), the environment's push on the links.
        contact_flags: 1 where a joint's |tau_ext| is over its threshold (with hysteresis).
        contact: 1 when any joint is flagged.
        torque_rate_nm_per_s: low-passed d tau / dt of the measured torques.
        impact: 1 while any |d tau / dt| is over the impact threshold.
        model_gravity_torque_nm: the model gravity torque at the estimated link angles.
        link_angles_rad: the estimated link angles theta_m - tau / k_s.
    """

    def __init__(self, arm_model: ArmModel, detection: DetectionParams = TSETSERUKOU_DETECTION, period_s: float = 0.001):
        super().__init__()
        arm = arm_model.arm
        n = arm.num_joints
        self._model = arm_model
        self._k_s = arm.params.spring_stiffness_nm_per_rad
        self._detection = detection
        self._period_s = period_s
        self._rate_gain = lowpass_gain(period_s, detection.rate_time_constant_s)
        self._angles_port = self.DeclareVectorInputPort("motor_angles_rad", n)
        self._torque_port = self.DeclareVectorInputPort("measured_torque_nm", n)
        self._declare_blocks(
            {"external": n, "flags": n, "rate": n, "previous": n, "tare": n, "gravity": n, "link": n, "impact": 1, "tared": 1}
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self._declare_block_output("external_torque_nm", "external")
        self._declare_block_output("contact_flags", "flags")
        self._declare_block_output("torque_rate_nm_per_s", "rate")
        self._declare_block_output("impact", "impact")
        self._declare_block_output("model_gravity_torque_nm", "gravity")
        self._declare_block_output("link_angles_rad", "link")
        self._declare_any_output("contact", "flags")

    def _update(self, context, discrete_state):
        d = self._detection
        x = self._read_blocks(context)
        torque = self._torque_port.Eval(context)
        link = link_angles_from_spring(self._angles_port.Eval(context), torque, self._k_s)
        gravity = self._model.torque_nm(link)
        if x["tared"][0] == 0.0:
            x["previous"] = torque
        tare, count = update_tare(x["tare"], int(x["tared"][0]), torque - gravity)
        x.update(tare=tare, tared=float(count))
        external = gravity_external_torque_nm(torque, gravity, x["tare"])
        raw_rate = (torque - x["previous"]) / self._period_s
        rate = x["rate"] + self._rate_gain * (raw_rate - x["rate"])
        flags = hysteresis_flags(x["flags"], external, d.on_threshold_nm, d.off_ratio * d.on_threshold_nm)
        x.update(
            external=external,
            flags=flags,
            rate=rate,
            impact=float(np.any(np.abs(rate) > d.impact_rate_nm_per_s)),
            previous=torque,
            gravity=gravity,
            link=link,
        )
        self._write_blocks(discrete_state, x)
