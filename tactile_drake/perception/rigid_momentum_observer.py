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
adds to it: r converges to tau_ext + Delta M q'' + Delta C v + Delta g, so the bound is taken on
each link's share of the whole inverse dynamics, sum_l factor_l |tau_l(q, v, q'')| (tau_l: the
torque that moves link l's body alone; at rest g_l), with q'' the encoders' rate difference over
a sample, through the residual's own lag (`lagged_model_bound_nm`: |lag(e)| <= lag(|e|)).

A held arm's tare (`tare_step`, `tared_threshold_nm`): while the arm rests (every joint slower
than REST_RATE_RAD_PER_S for REST_TIME_S), the model's error of its weight hardly changes, so a
second detector watches the residual's change from its tare, a low-pass of r (time constant
tau) held while a contact is flagged. Its threshold drops the model's bound for that of the
bound's change since the tare, sum_l factor_l |g_l(q) - G_l| with G_l the same low-pass of each
link's weight torque, and its noise is that of r - tare: for r an Ornstein-Uhlenbeck process of
rate K and y its low-pass of rate a = 1/tau, var(r - y) = sigma_r^2 K / (a + K). With the
Panda's links 5 % off, joints 2 and 4 allow 1.8-1.9 N m at rest; the tared detector 0.15 N m.
A joint is flagged by either detector; a contact that comes on slowly enough to be taken into
the tare is still caught by the first. The contact's torques (`contact_torque_nm`) are then
r - tare, with the tared thresholds as their noise (`contact_threshold_nm`), where the tare
serves (the arm rested when the flag rose), else r and the first thresholds.

Which link: a contact on link k pushes tau_ext = J_k^T F, whose entries for the joints beyond k
are zero (J_k does not depend on them). So the touched link is that of the most distal joint
whose residual is over its threshold (`touched_link`); a push whose line passes through a
distal joint's axis leaves that joint's torque zero too, and reads a link nearer the base.
"""

import typing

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


def lagged_model_bound_nm(lagged_bound_nm, bound_nm, gain_per_s: float, period_s: float) -> np.ndarray:
    """One sample of the model bound through the residual's lag, b_k = (1 - K T) b_(k-1) + K T
    bound_k: the residual is that lag of tau_ext plus the model's error, and a first-order lag
    of a signal is at most the same lag of its size."""
    KT = gain_per_s * period_s
    return (1.0 - KT) * np.asarray(lagged_bound_nm, dtype=float) + KT * np.asarray(bound_nm, dtype=float)


def detection_threshold_nm(residual_sigma_nm, model_bound_nm, sigmas: float = THRESHOLD_SIGMAS) -> np.ndarray:
    """A joint's contact threshold: `sigmas` times the residual's noise plus the model's bound."""
    return sigmas * np.asarray(residual_sigma_nm, dtype=float) + np.asarray(model_bound_nm, dtype=float)


# The held arm's tare: its rest (every joint slower than the rate for the time: four of the
# tare's time constants, by which it has taken in all but 2 % of the residual's level since the
# arm stopped or the observer started), and the low-pass's time constant.
REST_RATE_RAD_PER_S = 0.05
REST_TIME_S = 0.8
TARE_TIME_CONSTANT_S = 0.2


def tared_noise_nm(residual_sigma_nm, gain_per_s: float, tare_time_constant_s: float = TARE_TIME_CONSTANT_S) -> np.ndarray:
    """sigma of r - tare: sigma_r sqrt(K / (a + K)), a = 1 / tau (module docstring). Hand-worked:
    K = 25 1/s, tau = 0.2 s: 0.913 sigma_r."""
    a = 1.0 / tare_time_constant_s
    return np.asarray(residual_sigma_nm, dtype=float) * np.sqrt(gain_per_s / (a + gain_per_s))


def tared_threshold_nm(residual_sigma_nm, gravity_by_link_nm, tare_gravity_by_link_nm, mass_error, com_error, sensor_bias_nm, gain_per_s: float, sigmas: float = THRESHOLD_SIGMAS) -> np.ndarray:
    """The tared detector's threshold: `sigmas` times the noise of r - tare (`tared_noise_nm`),
    the model's bound on its change since the tare (`model_error_bound_nm` of g_l(q) - G_l), and
    what the sensors may read off the load beyond their noise."""
    change = np.asarray(gravity_by_link_nm, dtype=float) - np.asarray(tare_gravity_by_link_nm, dtype=float)
    return sigmas * tared_noise_nm(residual_sigma_nm, gain_per_s) + model_error_bound_nm(change, mass_error, com_error) + np.asarray(sensor_bias_nm, dtype=float)


def tare_step(tare_nm, tare_gravity_by_link_nm, residual_nm, gravity_by_link_nm, flagged: bool, gain: float):
    """One sample of the tare (and of each link's weight torque beside it): a low-pass of gain
    T / tau while no contact is flagged, held while one is. Returns (tare, tare's G)."""
    if flagged:
        return np.asarray(tare_nm, dtype=float), np.asarray(tare_gravity_by_link_nm, dtype=float)
    tare, G = np.asarray(tare_nm, dtype=float), np.asarray(tare_gravity_by_link_nm, dtype=float)
    return tare + gain * (np.asarray(residual_nm) - tare), G + gain * (np.asarray(gravity_by_link_nm) - G)


def rest_time_s(rest_s: float, velocity_rad_per_s, period_s: float, rest_rate_rad_per_s: float = REST_RATE_RAD_PER_S) -> float:
    """How long every joint has been slower than `rest_rate_rad_per_s`, s (0 on any faster)."""
    return rest_s + period_s if np.all(np.abs(velocity_rad_per_s) < rest_rate_rad_per_s) else 0.0


class HeldArmTare(typing.NamedTuple):
    """The tared detector's state: the tare (N m) and the links' shares beside it (n x n), how long
    the arm has rested (s), whether the tare serves the contact now flagged, its flags."""

    tare_nm: np.ndarray
    by_link_nm: np.ndarray
    rest_s: float
    serves: bool
    flags: np.ndarray


def held_arm_step(state: HeldArmTare, residual_nm, by_link_nm, velocity_rad_per_s, static_flags, was_flagged: bool, tared_threshold, period_s: float, tare_gain: float):
    """One sample of the held arm's tared detector (module docstring), beside the first one's
    `static_flags`: armed while a contact it served stays flagged, or, none flagged, once the arm
    has rested REST_TIME_S; its flags on |r - tare| over `tared_threshold` (off below half); the
    tare serving a contact whose flag rose while armed; the tare taken on while none is flagged.
    Returns (the next state, every flag: the first detector's or the tared one's)."""
    rest = rest_time_s(state.rest_s, velocity_rad_per_s, period_s)
    armed = (was_flagged and state.serves) or (not was_flagged and rest >= REST_TIME_S)
    residual = np.asarray(residual_nm, dtype=float)
    tared_flags = hysteresis_flags(state.flags, residual - state.tare_nm, tared_threshold, 0.5 * tared_threshold) if armed else np.zeros(len(residual), dtype=bool)
    flags = np.asarray(static_flags, dtype=bool) | tared_flags
    flagged = bool(flags.any())
    serves = flagged and (armed if not was_flagged else state.serves)
    tare, by_link = tare_step(state.tare_nm, state.by_link_nm, residual, by_link_nm, flagged, tare_gain)
    return HeldArmTare(tare, by_link, rest, serves, tared_flags), flags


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
        contact_torque_nm: the contact's torques, r - tare where the tare serves, else r (N m).
        contact_threshold_nm: their thresholds, the tared detector's or the first (N m).
        contact_flags: 1 where |r| is over its threshold, or where the arm rests |r - tare| over
            the tared threshold (each off below half of it).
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
        self._tare_gain = min(period_s / TARE_TIME_CONSTANT_S, 1.0)
        self._declare_blocks(
            {
                "residual": n, "threshold": n, "flags": n, "link": 1, "integral": n, "initial_momentum": n, "started": 1,
                "static_flags": n, "tared_flags": n, "tare": n, "tare_gravity": n * n, "rest_s": 1, "tare_serves": 1,
                "contact_torque": n, "contact_threshold": n, "model_bound": n, "last_velocity": n,
            },
            initial={"link": -1.0},
            outputs={
                "external_torque_nm": "residual", "threshold_nm": "threshold", "contact_flags": "flags", "touched_link": "link",
                "contact_torque_nm": "contact_torque", "contact_threshold_nm": "contact_threshold",
            },
            any_outputs={"contact": "flags"},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def residual_sigma_nm(self, mass_matrix) -> np.ndarray:
        """sigma_r per joint at this mass matrix (module docstring)."""
        return residual_noise_nm(self._torque_noise, momentum_noise_nm_s(mass_matrix, self._velocity_noise), self._gain, self._period_s)

    def _update(self, context, discrete_state):
        x = self._read_blocks(context)
        n = len(x["residual"])
        q, v, torque = self._q_port.Eval(context), self._v_port.Eval(context), self._torque_port.Eval(context)
        M, coriolis_transpose_v, gravity = self._dynamics.terms(q, v)
        momentum = M @ v
        first = x["started"][0] == 0.0
        acceleration = np.zeros(n) if first else (v - x["last_velocity"]) / self._period_s
        # Each link's share of the inverse dynamics (at rest, of the gravity): what its error acts on.
        G = self._dynamics.inverse_dynamics_by_link_nm(q, v, acceleration)
        bound = model_error_bound_nm(G, self._mass_error, self._com_error)
        if first:
            x.update(initial_momentum=momentum, started=1.0, model_bound=bound)
        residual, integral = momentum_residual_step(x["residual"], x["integral"], momentum, x["initial_momentum"], torque, gravity, coriolis_transpose_v, self._gain, self._period_s)
        sigma = self.residual_sigma_nm(M)
        model_bound = lagged_model_bound_nm(x["model_bound"], bound, self._gain, self._period_s)
        threshold = detection_threshold_nm(sigma, model_bound + self._sensor_bias)
        static_flags = hysteresis_flags(x["static_flags"], residual, threshold, 0.5 * threshold)
        # The held arm's tare and its detector (module docstring).
        held = HeldArmTare(residual if first else x["tare"], G if first else x["tare_gravity"].reshape(n, n), float(x["rest_s"][0]), bool(x["tare_serves"][0] > 0), x["tared_flags"] > 0)
        tared_threshold = tared_threshold_nm(sigma, G, held.by_link_nm, self._mass_error, self._com_error, self._sensor_bias, self._gain)
        tare = held.tare_nm
        held, flags = held_arm_step(held, residual, G, v, static_flags, bool(x["flags"].any()), tared_threshold, self._period_s, self._tare_gain)
        # The flagged joints (on over a threshold, off below half of it): the most distal one's link.
        x.update(
            residual=residual, integral=integral, threshold=threshold, flags=flags.astype(float), link=float(touched_link(flags, 0.5)),
            static_flags=static_flags.astype(float), tared_flags=held.flags.astype(float), tare=held.tare_nm, tare_gravity=held.by_link_nm.ravel(), rest_s=held.rest_s,
            tare_serves=float(held.serves), contact_torque=residual - tare if held.serves else residual, contact_threshold=tared_threshold if held.serves else threshold,
            model_bound=model_bound, last_velocity=v,
        )
        self._write_blocks(discrete_state, x)
