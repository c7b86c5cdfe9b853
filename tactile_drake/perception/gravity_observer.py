"""External joint torque from the gravity-torque reference (seed 000 section III-A)."""

import dataclasses

import numpy as np

from tactile_drake.base.filters import low_pass_gain, low_pass_step
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.joint_torque_observer import JointTorqueObserver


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


class GravityObserver(JointTorqueObserver):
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
        super().__init__(arm_model, detection, period_s)
        n = arm_model.arm.num_joints
        self._rate_gain = low_pass_gain(period_s, detection.rate_time_constant_s)
        self._declare_blocks(
            {"external": n, "flags": n, "rate": n, "previous": n, "tare": n, "gravity": n, "link": n, "impact": 1, "tare_count": 1},
            outputs={
                "external_torque_nm": "external",
                "contact_flags": "flags",
                "torque_rate_nm_per_s": "rate",
                "impact": "impact",
                "model_gravity_torque_nm": "gravity",
                "link_angles_rad": "link",
            },
            any_outputs={"contact": "flags"},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def _update(self, context, discrete_state):
        x = self._read_blocks(context)
        torque, link, gravity = self._read_sensors(context)
        if x["tare_count"][0] == 0.0:
            x["previous"] = torque
        self._update_tare(x, torque - gravity)
        external = gravity_external_torque_nm(torque, gravity, x["tare"])
        raw_rate = (torque - x["previous"]) / self._period_s
        rate = low_pass_step(x["rate"], raw_rate, self._rate_gain)
        x.update(
            external=external,
            flags=self._contact_flags(x["flags"], external),
            rate=rate,
            impact=float(np.any(np.abs(rate) > self._detection.impact_rate_nm_per_s)),
            previous=torque,
            gravity=gravity,
            link=link,
        )
        self._write_blocks(discrete_state, x)
