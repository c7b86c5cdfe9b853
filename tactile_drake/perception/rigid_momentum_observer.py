"""External joint torques of a rigid arm with joint-torque sensors, from a generalized-momentum
residual for n joints (De Luca's observer, as a Franka arm's tau_ext_hat), its detection
threshold derived from the sensors' noise and the model's stated error, and which link is touched.

The residual (`momentum_observer.momentum_residual_step`): with p = M(q) v and the measured joint
torques tau_J (link side, so the drives' friction is not in them),

    r = K (p - p(0) - integral_0^t (tau_J - g + C^T v + r) dt),   r' = K (tau_ext - r).

The threshold, derived (`residual_noise_nm`, `model_error_bound_nm`): sampled at T, the residual
obeys r_k = (1 - KT) r_(k-1) + KT tau_ext - KT n_k + K (nu_k - nu_(k-1)), with n the torque
sensor's noise (sigma_tau) and nu the momentum's (sigma_p = sigma_v |row of M|, the encoders'
rate noise). As a stationary AR(1) process its variance is
    sigma_r^2 = (KT sigma_tau^2 + 2 K^2 sigma_p^2) / (2 - KT).
At rest the model's error moves r by g_model(q) - g(q) = sum over links of Delta g_l: a link whose
mass is off by e_m and whose centre of mass is off by e_c (from its body's origin) holds a torque
off by at most ((1 + |e_m|)(1 + |e_c|) - 1) |g_l(q)|. A joint's threshold is 6 sigma_r (one false
flag in about 10^9 samples of white noise) plus that bound, plus what the sensors may read off
the load beyond their noise (their rated non-linearity). In motion the error's inertial part
(Delta M q'' + Delta C v) adds to it: the bound is for a slow arm, and says so.

Which link: a contact on link k pushes tau_ext = J_k^T F, whose entries for the joints beyond k
are zero (J_k does not depend on them). So the touched link is that of the most distal joint
whose residual is over its threshold (`touched_link`); a push whose line passes through a
distal joint's axis leaves that joint's torque zero too, and reads a link nearer the base.
"""

import numpy as np

from tactile_drake.base.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.perception.contact_detection import hysteresis_flags
from tactile_drake.perception.momentum_observer import momentum_residual_step
from tactile_drake.perception.rigid_arm_dynamics import RigidArmDynamics, per_joint_fractions

# Standard deviations of white noise a joint's threshold sits above.
THRESHOLD_SIGMAS = 6.0


def residual_noise_nm(torque_noise_nm, momentum_noise_nm_s, gain_per_s: float, period_s: float) -> np.ndarray:
    """sigma_r = sqrt((K T sigma_tau^2 + 2 K^2 sigma_p^2) / (2 - K T)): the residual's standard
    deviation from white torque noise sigma_tau (N m) and white momentum noise sigma_p (N m s),
    per joint (module docstring)."""
    KT = gain_per_s * period_s
    if not 0.0 < KT < 2.0:
        raise ValueError(f"gain {gain_per_s} 1/s at {period_s} s: the discrete observer is stable for 0 < K T < 2")
    tau, p = np.asarray(torque_noise_nm, dtype=float), np.asarray(momentum_noise_nm_s, dtype=float)
    return np.sqrt((KT * tau**2 + 2.0 * gain_per_s**2 * p**2) / (2.0 - KT))


def momentum_noise_nm_s(mass_matrix, velocity_noise_rad_per_s) -> np.ndarray:
    """sigma_p per joint: p_i = sum_j M_ij v_j with independent rate noise sigma_v (rad/s) on each
    joint, sigma_p,i = sqrt(sum_j M_ij^2 sigma_v,j^2)."""
    M, sigma_v = np.asarray(mass_matrix, dtype=float), np.broadcast_to(np.asarray(velocity_noise_rad_per_s, dtype=float), (len(mass_matrix),))
    return np.sqrt((M**2) @ sigma_v**2)


def model_error_bound_nm(gravity_by_link_nm, mass_error, com_error) -> np.ndarray:
    """|g_model - g| at rest at most sum_l ((1 + |e_m,l|)(1 + |e_c,l|) - 1) |g_l| per joint, with g_l
    the torque holding link l's weight alone (`RigidArmDynamics.gravity_by_link_nm`)."""
    G = np.abs(np.asarray(gravity_by_link_nm, dtype=float))
    factor = (1.0 + np.abs(np.asarray(mass_error, dtype=float))) * (1.0 + np.abs(np.asarray(com_error, dtype=float))) - 1.0
    return factor @ G


def detection_threshold_nm(residual_sigma_nm, model_bound_nm, sigmas: float = THRESHOLD_SIGMAS) -> np.ndarray:
    """A joint's contact threshold: `sigmas` times the residual's noise plus the model's bound."""
    return sigmas * np.asarray(residual_sigma_nm, dtype=float) + np.asarray(model_bound_nm, dtype=float)


def touched_link(residual_nm, threshold_nm) -> int:
    """The index (0-based, base to tip) of the link moved by the most distal joint whose |residual|
    is over its threshold; -1 where none is."""
    over = np.flatnonzero(np.abs(np.asarray(residual_nm)) > np.asarray(threshold_nm))
    return int(over[-1]) if len(over) else -1


class RigidMomentumObserver(DiscreteBlocksSystem):
    """The momentum residual of a rigid arm with joint-torque sensors, sampled every `period_s`;
    per-joint contact flags over the derived threshold (with hysteresis: off below half of it),
    and the touched link.

    It reads what the arm's sensors give (the encoders' angles and rates, the torque sensors) and
    its own model (`RigidArmDynamics`, with whatever error it was given); never the plant.

    Args:
        dynamics: the observer's model of the arm.
        torque_noise_nm: the torque sensors' noise, per joint (N m): the threshold's.
        velocity_noise_rad_per_s: the encoders' rate noise (rad/s).
        model_error: (mass, com) fractions per joint that the threshold allows for (the stated
            tolerance of the model; not its true error, which the observer cannot know).
        sensor_bias_nm: what the torque sensors may read off the load beyond their noise (their
            rated non-linearity), per joint (N m): added to the threshold.
        gain_per_s: K, the residual's bandwidth (1/s).

    Input ports:
        joint_angles_rad, joint_velocities_rad_per_s: the encoders.
        measured_torque_nm: the joint-torque sensors (N m).
    Output ports:
        external_torque_nm: r, a first-order lag of tau_ext (N m).
        threshold_nm: each joint's threshold at this pose (N m).
        contact_flags: 1 where |r| is over its threshold (off below half of it).
        contact: 1 while any joint is flagged.
        touched_link: [the 0-based index of the touched link (`touched_link`), -1 for none].
    """

    def __init__(self, dynamics: RigidArmDynamics, torque_noise_nm, velocity_noise_rad_per_s: float, model_error=((), ()), sensor_bias_nm=0.0, gain_per_s: float = 25.0, period_s: float = 0.001):
        super().__init__()
        n = dynamics.num_joints
        self._dynamics, self._gain, self._period_s = dynamics, gain_per_s, period_s
        self._torque_noise = np.broadcast_to(np.asarray(torque_noise_nm, dtype=float), (n,)).copy()
        self._velocity_noise = velocity_noise_rad_per_s
        self._sensor_bias = np.broadcast_to(np.asarray(sensor_bias_nm, dtype=float), (n,)).copy()
        mass, com = model_error
        self._mass_error, self._com_error = per_joint_fractions(mass, n, "model_error (mass)"), per_joint_fractions(com, n, "model_error (com)")
        self._q_port = self.DeclareVectorInputPort("joint_angles_rad", n)
        self._v_port = self.DeclareVectorInputPort("joint_velocities_rad_per_s", n)
        self._torque_port = self.DeclareVectorInputPort("measured_torque_nm", n)
        self._declare_blocks(
            {"residual": n, "threshold": n, "flags": n, "link": 1, "integral": n, "initial_momentum": n, "started": 1},
            initial={"link": -1.0},
            outputs={"external_torque_nm": "residual", "threshold_nm": "threshold", "contact_flags": "flags", "touched_link": "link"},
            any_outputs={"contact": "flags"},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def threshold_nm(self, q_rad, mass_matrix) -> np.ndarray:
        """The derived threshold at joint angles `q_rad` (module docstring)."""
        sigma = residual_noise_nm(self._torque_noise, momentum_noise_nm_s(mass_matrix, self._velocity_noise), self._gain, self._period_s)
        bound = model_error_bound_nm(self._dynamics.gravity_by_link_nm(q_rad), self._mass_error, self._com_error)
        return detection_threshold_nm(sigma, bound + self._sensor_bias)

    def _update(self, context, discrete_state):
        x = self._read_blocks(context)
        q, v, torque = self._q_port.Eval(context), self._v_port.Eval(context), self._torque_port.Eval(context)
        M, coriolis_transpose_v, gravity = self._dynamics.terms(q, v)
        momentum = M @ v
        if x["started"][0] == 0.0:
            x.update(initial_momentum=momentum, started=1.0)
        residual, integral = momentum_residual_step(x["residual"], x["integral"], momentum, x["initial_momentum"], torque, gravity, coriolis_transpose_v, self._gain, self._period_s)
        threshold = self.threshold_nm(q, M)
        flags = hysteresis_flags(x["flags"], residual, threshold, 0.5 * threshold)
        # The flagged joints (on over the threshold, off below half of it): the most distal one's link.
        x.update(residual=residual, integral=integral, threshold=threshold, flags=flags, link=float(touched_link(flags, 0.5)))
        self._write_blocks(discrete_state, x)
