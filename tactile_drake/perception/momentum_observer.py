"""External joint torque from a generalized-momentum residual: valid at speed (beyond seed 000)."""

import numpy as np

from tactile_drake.base.filters import low_pass_gain, low_pass_step
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.gravity_observer import DetectionParams
from tactile_drake.perception.joint_torque_observer import JointTorqueObserver

# Above the residual's largest error in 10 s of free motion at three times the probe example's
# speed (0.032, 0.020, 0.005, 0.011 Nm; mostly noise, about K M sigma_v, the momentum's noise
# through the observer gain, so it hardly grows with speed).
TSETSERUKOU_MOMENTUM_DETECTION = DetectionParams(
    on_threshold_nm=np.array([0.04, 0.04, 0.015, 0.015]),
    impact_rate_nm_per_s=np.array([12.5, 10.5, 4.5, 4.5]),
)


def momentum_residual_step(residual, integral, momentum, initial_momentum, spring_torque, gravity_torque, coriolis_transpose_v, gain, period_s):
    """One step of the generalized-momentum observer (De Luca's residual, discretised).

    The links obey M(q) qdd + C(q, v) v = tau_s - tau_g(q) + tau_ext, with tau_g the torque the
    springs carry at rest. With p = M v, pdot = tau_s - tau_g + C^T v + tau_ext (since
    Mdot = C + C^T), so the residual

        r = K (p - p(0) - integral_0^t (tau_s - tau_g + C^T v + r) dt)

    obeys rdot = K (tau_ext - r): a first-order lag of tau_ext, with no acceleration needed.
    Returns (residual, integral) after the step.
    """
    integral = integral + period_s * (spring_torque - gravity_torque + coriolis_transpose_v + residual)
    residual = gain * (momentum - initial_momentum - integral)
    return residual, integral


class MomentumObserver(JointTorqueObserver):
    """A generalized-momentum residual observer on the same signals as the gravity observer
    (motor encoders and torque sensors), with the model plant's M(q), C(q, v) v and gravity.
    Link angles are theta_m - tau / k_s; link rates their low-passed difference; C^T v is
    Mdot v - C v, with Mdot from successive mass matrices. The sensors are tared at rest, as in
    the gravity observer.

    Python, not a C++ SymbolicVectorSystem: its M(q) and C(q, v) v as symbolic expressions are
    thousands of nodes each (Drake evaluates the trees with no shared subexpressions): gravity
    and M took 0.74 ms a tick, with C v 2.2 ms, against the pinocchio model's tens of
    microseconds.

    Input ports:
        motor_angles_rad: the motor encoders.
        measured_torque_nm: the torque sensors.
    Output ports:
        external_torque_nm: the residual r, a lagged tau_ext (Nm), per joint.
        contact_flags, contact: as the gravity observer's, on r.
    """

    def __init__(
        self,
        arm_model: ArmModel,
        detection: DetectionParams = TSETSERUKOU_MOMENTUM_DETECTION,
        gain_per_s: float = 25.0,
        velocity_time_constant_s: float = 0.03,
        period_s: float = 0.001,
    ):
        super().__init__(arm_model, detection, period_s)
        n = arm_model.arm.num_joints
        self._gain = gain_per_s
        self._velocity_gain = low_pass_gain(period_s, velocity_time_constant_s)
        self._declare_blocks(
            {
                "residual": n,
                "integral": n,
                "flags": n,
                "link": n,
                "velocity": n,
                "mass_matrix": n * n,
                "initial_momentum": n,
                "tare": n,
                "tare_count": 1,
                "started": 1,
            },
            outputs={"external_torque_nm": "residual", "contact_flags": "flags"},
            any_outputs={"contact": "flags"},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def _update(self, context, discrete_state):
        n, T = len(self._k_s), self._period_s
        x = self._read_blocks(context)
        torque, link, gravity = self._read_sensors(context)
        M = self._model.mass_matrix(link)
        if x["started"][0] == 0.0:
            x.update(link=link, mass_matrix=M.ravel(), started=1.0)
        self._update_tare(x, torque - gravity)
        velocity = low_pass_step(x["velocity"], (link - x["link"]) / T, self._velocity_gain)
        M_dot = (M - x["mass_matrix"].reshape(n, n)) / T
        coriolis_transpose_v = M_dot @ velocity - self._model.coriolis_torque_nm(link, velocity)
        momentum = M @ velocity
        residual, integral = momentum_residual_step(
            x["residual"],
            x["integral"],
            momentum,
            x["initial_momentum"],
            torque - x["tare"],
            gravity,
            coriolis_transpose_v,
            self._gain,
            T,
        )
        flags = self._contact_flags(x["flags"], residual)
        x.update(residual=residual, integral=integral, flags=flags, link=link, velocity=velocity, mass_matrix=M.ravel())
        self._write_blocks(discrete_state, x)
