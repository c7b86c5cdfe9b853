"""External joint torque from the gravity-torque reference (seed 000 section III-A)."""

import dataclasses

import numpy as np
from pydrake.systems.framework import Diagram

from tactile_drake.base.filters import low_pass_gain, low_pass_step
from tactile_drake.base.symbolic_blocks import SymbolicBlocks, any_of, if_else, indicator
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.contact_detection import hysteresis_flags, link_angles_from_spring, tare_samples, update_tare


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


def gravity_observer_step(x: dict, motor_angles_rad, measured_torque_nm, gravity_torque, k_s, detection: DetectionParams, tare_count: int, rate_gain: float, period_s: float) -> dict:
    """One sample of the gravity observer in plain numpy, the reference its C++ update is tested
    against. `x`: the blocks (external, flags, rate, previous, tare, tare_count, gravity, link,
    impact, contact) before the sample; `gravity_torque(link_angles)` the model's; `tare_count`
    the samples the tare averages. Returns the blocks after it.

    The link angles behind the springs are theta_m - tau / k_s; the sensors' offset from the
    model over the first samples is their tare; tau_ext = tau_g(theta) - (tau - tare) (seed 000
    eq. 1); each joint's flag rises over its threshold and falls under `off_ratio` of it; the
    impact flag is any |d tau / dt| (a low-passed backward difference) over its bound."""
    torque = np.asarray(measured_torque_nm, dtype=float)
    link = link_angles_from_spring(motor_angles_rad, torque, k_s)
    gravity = gravity_torque(link)
    previous = torque if x["tare_count"] == 0 else x["previous"]
    tare, count = update_tare(x["tare"], int(x["tare_count"]), torque - gravity, tare_count)
    external = gravity_external_torque_nm(torque, gravity, tare)
    rate = low_pass_step(x["rate"], (torque - previous) / period_s, rate_gain)
    flags = hysteresis_flags(x["flags"], external, detection.on_threshold_nm, detection.off_ratio * detection.on_threshold_nm).astype(float)
    impact = float(np.any(np.abs(rate) > detection.impact_rate_nm_per_s))
    return dict(external=external, flags=flags, rate=rate, previous=torque, tare=tare, tare_count=count, gravity=gravity, link=link, impact=impact, contact=float(flags.any()))


class GravityObserver(Diagram):
    """Compares the measured joint torques with the model gravity torque (seed 000 eq. 1, from
    the model plant) to give the external torque; raises per-joint contact flags with hysteresis
    and an impact flag on the torque derivative (the seed's Fig. 5(f)). Valid when the arm moves
    slowly: inertial torques are not in its reference. The first 50 ms tare the sensors (their
    offset from the model at rest), as a real arm zeroes its sensors before it moves.

    One sample is `gravity_observer_step`; here it is a discrete SymbolicVectorSystem
    (`base/symbolic_blocks.py`), the model's gravity torque its expressions in the link angles
    (`ArmModel.torque_expressions`), so that Drake evaluates it in C++ at every sample.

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
        n = arm_model.arm.num_joints
        k_s = arm_model.arm.params.spring_stiffness_nm_per_rad
        b = SymbolicBlocks(
            {"motor_angles_rad": n, "measured_torque_nm": n},
            {"external": n, "flags": n, "rate": n, "previous": n, "tare": n, "gravity": n, "link": n, "impact": 1, "tare_count": 1},
        )
        # numpy reads the floating-point flags after a loop over objects, which Drake's symbolic
        # arithmetic leaves set (its NaN checks): nothing is computed here, so the warnings are noise.
        with np.errstate(invalid="ignore", divide="ignore"):
            torque = b.input("measured_torque_nm")
            link_of_inputs = link_angles_from_spring(b.input("motor_angles_rad"), torque, k_s)
            link = b.computed("link", link_of_inputs)
            gravity = b.computed("gravity", arm_model.torque_expressions(link_of_inputs))
            count, samples = b.value("tare_count")[0], tare_samples(period_s)
            previous = if_else(count == 0.0, torque, b.value("previous"))
            taring = count < float(samples)
            tare = if_else(taring, b.value("tare") + (torque - gravity - b.value("tare")) / (count + 1.0), b.value("tare"))
            external = gravity_external_torque_nm(torque, gravity, tare)
            rate = low_pass_step(b.value("rate"), (torque - previous) / period_s, float(low_pass_gain(period_s, detection.rate_time_constant_s)))
            on = np.asarray(detection.on_threshold_nm, dtype=float)
            magnitude = [abs(e) for e in external]
            raised = indicator([m > float(t) for m, t in zip(magnitude, on)])
            held = indicator([m > float(detection.off_ratio * t) for m, t in zip(magnitude, on)])
            flags = if_else([f > 0.5 for f in b.value("flags")], held, raised)
            impacts = indicator([abs(r) > float(t) for r, t in zip(rate, detection.impact_rate_nm_per_s)])
            updates = dict(
                external=external,
                flags=flags,
                rate=rate,
                previous=torque,
                tare=tare,
                tare_count=if_else(taring, count + 1.0, count),
                gravity=gravity,
                link=link,
                impact=any_of(impacts),
            )
        outputs = {
            "external_torque_nm": "external",
            "contact_flags": "flags",
            "contact": [any_of(b.value("flags"))],
            "torque_rate_nm_per_s": "rate",
            "impact": "impact",
            "model_gravity_torque_nm": "gravity",
            "link_angles_rad": "link",
        }
        b.build_into(self, updates, outputs, period_s, "gravity_observer")
