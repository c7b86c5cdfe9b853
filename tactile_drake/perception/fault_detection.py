"""How a controller notices a failing sensor from what it has, as plain
functions: its encoder angles, its measured torques and its own motor commands. Nothing here
knows which fault was injected, nor the plant's state or contacts.

Two kinds of evidence:

- Signatures of a broken channel, which no healthy sensor gives. A sensor with white noise of
  at least half an ADC step (the rating: 0.05 % of full scale against 12-bit steps of 0.049 %)
  does not repeat one value `stuck_samples` times running (stuck), nor read exactly 0 for
  `zero_samples` running where the model says its joint carries the arm's weight (zero); it
  does not sit at its full scale (saturation); its second differences, whose variance is 6
  sigma^2 for white noise and which a smooth torque hardly moves, keep to its rating (noise);
  and the share of samples equal to the one before keeps near what its noise gives, about a
  quarter (dropped samples repeat the last one).
- The motor's own dynamics, which the torque sensor's spring closes: J_m theta_m'' =
  tau_command - tau_spring - b theta_m' - friction. A motor-side momentum residual (De Luca's,
  on the rotor alone: `motor_residual_step`) of the commands, the encoder's rates and the
  measured torque follows whatever the reading leaves out. Healthy, it stays within the sensor's
  rated non-linearity and the friction model's error; a bias drift, a zero reading under load or
  a sensor stuck while the load changes takes it out. An encoder whose count stays while the
  motor loop's command changes by what would turn a free rotor many counts, and the net drive on
  the rotor (command less measured torque) is beyond what friction can hold, has stopped (the
  motor was commanded to move; so driven it accelerates: it turned, unseen); so has one whose
  turning motor's count stops while the residual leaves its bound. The command's change alone
  is no evidence: a healthy rotor held by its friction sees its command swing with the spring's
  torque (a forearm chattering on a wall: 1 N m at the shoulder, the rotor still); nor is the
  drive alone: a torque reading's fault unbalances it on a still rotor whose command is steady.
"""

import dataclasses
import math
from typing import NamedTuple

import numpy as np

from tactile_drake.hardware.friction import coulomb_friction_nm


@dataclasses.dataclass(frozen=True)
class FaultDetectionParams:
    """What the monitor knows of the sensors and motors (their ratings and model), and its
    thresholds. Arrays have one entry per joint."""

    full_scale_nm: np.ndarray  # the torque sensors' range
    noise_nm: np.ndarray  # their rated noise (standard deviation)
    resolution_nm: np.ndarray  # their ADC step (0: none)
    nonlinearity_nm: np.ndarray  # their rated non-linearity (the largest deviation from the line)
    rotor_inertia_kg_m2: np.ndarray  # the motors' reflected inertia
    motor_damping_nm_s_per_rad: np.ndarray  # the drives' viscous friction
    coulomb_friction_nm: np.ndarray  # the drives' Coulomb friction ...
    friction_velocity_rad_per_s: float  # ... and its regularisation
    motor_torque_limit_nm: np.ndarray  # where the drives clip the command
    motor_stiffness_nm_per_rad: np.ndarray  # the motor position loop's stiffness
    encoder_resolution_rad: float  # one count of the motor encoders
    period_s: float = 0.001
    saturation_fraction: float = 0.98  # |reading| at this share of full scale is at the rail ...
    saturation_samples: int = 3  # ... for this many samples running
    zero_samples: int = 20  # exact zeros running, where the model's gravity torque is over ...
    zero_min_gravity_steps: float = 10.0  # ... this many ADC steps (or noise deviations)
    stuck_samples: int = 40  # one value repeated this many times running
    # Where the motor residual is out of its bound too, this many samples of a signature confirm it.
    confirm_samples: int = 5
    repeat_time_constant_s: float = 0.1  # the running share of repeated samples ...
    repeat_margin: float = 0.25  # ... may exceed what the noise gives by this much
    noise_time_constant_s: float = 0.05  # the running mean of squared second differences ...
    noise_variance_ratio: float = 9.0  # ... over this times its rated value: noise over 3 sigma
    residual_gain_per_s: float = 20.0  # the motor residual's bandwidth
    residual_friction_share: float = 0.5  # the friction model's error, a share of the Coulomb friction
    residual_margin_nm: np.ndarray = None  # added to the bound: noise and timing (default 10 sigma)
    frozen_samples: int = 20  # an encoder count unchanged this long ...
    # ... while the command has changed by the motor loop's stiffness times this many counts
    # (and eight deviations of the torque's noise), and the net drive on the rotor has been
    # beyond what friction holds (`held_drive_nm`) the last `confirm_samples`.
    frozen_command_counts: float = 16.0
    # A motor that turned this many counts a sample cannot keep one count `confirm_samples`
    # running: if it does while the residual is out of its bound, its encoder stopped.
    moving_counts_per_sample: float = 2.0
    warmup_s: float = 0.1  # the residual and the running shares settle this long first

    def residual_bound_nm(self) -> np.ndarray:
        """The motor residual's healthy bound: the sensor's non-linearity, the friction model's
        error and a margin for noise and the one-sample offsets between the signals."""
        margin = 10.0 * self.noise_nm if self.residual_margin_nm is None else self.residual_margin_nm
        return self.nonlinearity_nm + self.residual_friction_share * self.coulomb_friction_nm + margin

    def signatures_apply(self) -> np.ndarray:
        """Where the noise makes repeats improbable: the rating at least half an ADC step."""
        return (self.noise_nm > 0) & ((self.resolution_nm == 0) | (self.noise_nm >= 0.5 * self.resolution_nm))


def repeat_probability(noise_nm: float, resolution_nm: float) -> float:
    """The chance that two successive samples of a steady load read the same ADC code: the
    difference D ~ N(0, 2 sigma^2) of their noise, over a uniformly placed step q, gives
    P = E[max(0, 1 - |D| / q)] (0 without quantisation, 1 without noise)."""
    if resolution_nm <= 0:
        return 0.0
    if noise_nm <= 0:
        return 1.0
    s = math.sqrt(2.0) * noise_nm / resolution_nm  # D's deviation in steps
    # E[max(0, 1 - |D|)] for D ~ N(0, s^2) in closed form.
    phi = math.exp(-0.5 / s**2) / math.sqrt(2.0 * math.pi)
    return math.erf(1.0 / (math.sqrt(2.0) * s)) - 2.0 * s * (1.0 / math.sqrt(2.0 * math.pi) - phi)


def second_difference_variance(noise_nm, resolution_nm):
    """E[(x_k - 2 x_k-1 + x_k-2)^2] of white noise of deviation sigma and the quantisation's
    uniform error (q^2 / 12 a sample): (1 + 4 + 1) (sigma^2 + q^2 / 12)."""
    return 6.0 * (np.asarray(noise_nm) ** 2 + np.asarray(resolution_nm) ** 2 / 12.0)


def motor_residual_step(residual, integral, momentum, initial_momentum, command_nm, torque_nm, rate_rad_per_s, friction_nm, joint: "JointLimits", params: FaultDetectionParams):
    """One step of one joint's motor-side momentum residual, in plain floats:

        r = K (J_m w - J_m w(0) - integral (tau_command - tau_measured - b w + friction(w) + r) dt)

    obeys r' = K (e - r), e the reading's error tau_measured - tau_spring for a healthy encoder
    (J_m w' = tau_command - tau_spring - ...): what the motor's model leaves out. The command is
    the drive's, clipped at its limit; `friction_nm` is the drive's smoothed Coulomb friction at
    the rate (`hardware.friction.coulomb_friction_nm`). `joint` holds the joint's motor
    constants. Returns (residual, integral)."""
    command = min(max(command_nm, -joint.motor_torque_limit_nm), joint.motor_torque_limit_nm)
    drive = command - torque_nm - joint.motor_damping_nm_s_per_rad * rate_rad_per_s + friction_nm
    integral = integral + params.period_s * (drive + residual)
    residual = params.residual_gain_per_s * (momentum - initial_momentum - integral)
    return residual, integral


class JointLimits(NamedTuple):
    """One joint's thresholds for `detect_step` (from FaultDetectionParams) and its motor's
    constants, as plain floats: the step runs at the sensors' rate, one joint at a time."""

    residual_bound_nm: float  # FaultDetectionParams.residual_bound_nm
    signatures: bool  # where the noise makes repeats improbable (signatures_apply)
    repeat_share: float  # the share of repeats the noise gives (repeat_probability) ...
    dropped_share: float  # ... and over which samples are being lost
    second_difference_nm2: float  # the healthy mean of squared second differences ...
    noisy_nm2: float  # ... and over which the noise is beyond its rating
    rail_nm: float  # |reading| at the rail
    zero_gravity_nm: float  # the least gravity torque under which a zero reading is wrong
    commanded_nm: float  # a command change that would turn a free rotor (encoder_stop) ...
    held_drive_nm: float  # ... and the most net drive friction holds a still rotor against
    rotor_inertia_kg_m2: float  # the motor's reflected inertia
    motor_damping_nm_s_per_rad: float  # its drive's viscous friction
    motor_torque_limit_nm: float  # where the drive clips the command


@dataclasses.dataclass(frozen=True)
class DetectionLimits:
    """The thresholds of `detect_step`, computed once from FaultDetectionParams."""

    joints: tuple  # a JointLimits per joint
    moving_rad_per_s: float  # a motor's rate at which its count changes every sample (encoder_stop)


def held_drive_nm(params: FaultDetectionParams) -> np.ndarray:
    """The most net drive |tau_command - tau_measured| a healthy rotor at rest can have, per
    joint. At rest J_m theta_m'' = 0 = tau_command - tau_spring - friction, so the drive is the
    friction's, at most its Coulomb level tau_c; the reading is off the spring's torque by at
    most its rated non-linearity; and eight deviations of noise. Above it the rotor accelerates:
    an excess of 0.1 N m turns the elbow's rotor (0.005 kg m^2) one count (31 urad) in 2 ms.
    (The residual's bound adds a share of tau_c for the friction model's error, an error that
    integrates over the rotor's motion; a still rotor's drive meets the Coulomb level itself.)"""
    return np.asarray(params.coulomb_friction_nm) + params.nonlinearity_nm + 8.0 * params.noise_nm


def detection_limits(params: FaultDetectionParams) -> DetectionLimits:
    """The thresholds of `detect_step` from the sensors' ratings and the monitor's settings."""
    healthy = second_difference_variance(params.noise_nm, params.resolution_nm)
    per_joint = {
        "residual_bound_nm": params.residual_bound_nm(),
        "signatures": params.signatures_apply(),
        "repeat_share": np.array([repeat_probability(s, q) for s, q in zip(params.noise_nm, params.resolution_nm)]),
        "second_difference_nm2": healthy,
        "noisy_nm2": params.noise_variance_ratio * healthy,
        "rail_nm": params.saturation_fraction * params.full_scale_nm,
        "zero_gravity_nm": params.zero_min_gravity_steps * np.maximum(params.resolution_nm, params.noise_nm),
        "commanded_nm": params.motor_stiffness_nm_per_rad * params.frozen_command_counts * params.encoder_resolution_rad + 8.0 * params.noise_nm,
        "held_drive_nm": held_drive_nm(params),
        "rotor_inertia_kg_m2": params.rotor_inertia_kg_m2,
        "motor_damping_nm_s_per_rad": params.motor_damping_nm_s_per_rad,
        "motor_torque_limit_nm": params.motor_torque_limit_nm,
    }
    per_joint["dropped_share"] = per_joint["repeat_share"] + params.repeat_margin
    n = len(params.full_scale_nm)
    columns = {name: np.broadcast_to(np.asarray(value), (n,)).tolist() for name, value in per_joint.items()}
    joints = tuple(JointLimits(**{name: column[j] for name, column in columns.items()}) for j in range(n))
    return DetectionLimits(joints=joints, moving_rad_per_s=params.moving_counts_per_sample * params.encoder_resolution_rad / params.period_s)


# The monitor's running state, per joint unless it says otherwise: what `detect_step` carries
# from one sample to the next (the monitor system keeps it as named discrete-state blocks).
STATE_SIZES = {
    "residual": "n", "integral": "n", "initial_momentum": "n",
    "previous_angles": "n", "previous_torque": "n", "previous2_torque": "n",
    # How many samples running each joint's reading has repeated, read zero, sat at the rail,
    # its encoder's count stayed, and stayed while commanded to move under a net drive friction
    # cannot hold: RUNS rows of n.
    "runs": "runs", "frozen_command": "n", "moving_rate": "n",
    "repeat_share": "n", "second_difference_mean": "n", "samples": 1,
}

RUNS = ("repeat", "zero", "rail", "frozen", "driven")

# The kinds `detect_step` names, in the order it tries them at each joint.
DETECTED_ORDER = ("saturation", "zero", "stuck", "noise", "encoder_stop", "dropped", "bias_drift")


def initial_state(num_joints: int, limits: DetectionLimits) -> dict:
    """The state before the first sample (lists of floats, per STATE_SIZES): the running share
    of repeats at its healthy value, the second differences' mean at theirs."""
    sizes = {"n": num_joints, "runs": len(RUNS) * num_joints}
    state = {name: [0.0] * sizes.get(size, size) for name, size in STATE_SIZES.items()}
    state["repeat_share"] = [joint.repeat_share for joint in limits.joints]
    state["second_difference_mean"] = [joint.second_difference_nm2 for joint in limits.joints]
    return state


def detect_step(state: dict, angles_rad, torque_nm, command_nm, gravity_nm, params: FaultDetectionParams, limits: DetectionLimits):
    """One sample of the monitor: updates `state` (in place; lists of floats, `initial_state`'s)
    from the encoders' angles, the measured torques and the motor commands, and returns
    (kind, joint) of a fault it sees now, or None. `gravity_nm` is () -> the model's gravity
    torque at the angles (evaluated only when a zero reading asks for it); `limits` are
    `detection_limits(params)`. Plain floats, a joint at a time: on four joints, numpy's
    per-call cost is most of the work (about 1 us an operation against 40 ns).

    Kinds, in the order they are tried at each joint (DETECTED_ORDER): saturation, zero, stuck,
    noise, encoder_stop, dropped, and a motor residual out of its bound that no signature
    explains: bias_drift.
    """
    angles, torque, command = _floats(angles_rad), _floats(torque_nm), _floats(command_nm)
    T = params.period_s
    if state["samples"][0] == 0:
        state.update(previous_angles=angles, previous_torque=torque, previous2_torque=torque, frozen_command=command, samples=[1.0])
        return None
    first = state["samples"][0] == 1
    n = len(angles)
    residual, integral, initial_momentum = state["residual"], state["integral"], state["initial_momentum"]
    frozen_command, runs, moving_rate = state["frozen_command"], state["runs"], state["moving_rate"]
    repeat_share, second_difference_mean = state["repeat_share"], state["second_difference_mean"]
    previous_angles, previous_torque, previous2_torque = state["previous_angles"], state["previous_torque"], state["previous2_torque"]
    repeat_rate, noise_rate = T / params.repeat_time_constant_s, T / params.noise_time_constant_s
    rates = [(a - p) / T for a, p in zip(angles, previous_angles)]
    # The drives' smoothed Coulomb friction at those rates, one call for all the joints.
    friction = coulomb_friction_nm(rates, params.coulomb_friction_nm, params.friction_velocity_rad_per_s).tolist()
    for j, joint in enumerate(limits.joints):
        rate = rates[j]
        momentum = joint.rotor_inertia_kg_m2 * rate
        if first:
            initial_momentum[j] = momentum
        residual[j], integral[j] = motor_residual_step(residual[j], integral[j], momentum, initial_momentum[j], command[j], torque[j], rate, friction[j], joint, params)
        repeated = torque[j] == previous_torque[j]
        frozen = angles[j] == previous_angles[j]
        if not frozen:
            frozen_command[j] = command[j]
            moving_rate[j] = abs(rate)  # before the count stayed
        limit = joint.motor_torque_limit_nm
        drive = min(max(command[j], -limit), limit) - torque[j]
        driven = frozen and abs(command[j] - frozen_command[j]) > joint.commanded_nm and abs(drive) > joint.held_drive_nm
        holds = (repeated, torque[j] == 0.0, abs(torque[j]) >= joint.rail_nm, frozen, driven)
        for k, held in enumerate(holds):  # how many samples running each has held
            runs[k * n + j] = runs[k * n + j] + 1.0 if held else 0.0
        repeat_share[j] += repeat_rate * ((1.0 if repeated else 0.0) - repeat_share[j])
        # Each sample's square is capped at 100 times the healthy mean: an impact's kink is one
        # large sample, noise is many.
        d2 = torque[j] - 2.0 * previous_torque[j] + previous2_torque[j]
        capped = min(d2 * d2, 100.0 * joint.second_difference_nm2)
        second_difference_mean[j] += noise_rate * (capped - second_difference_mean[j])
    state.update(previous2_torque=previous_torque, previous_torque=torque, previous_angles=angles, samples=[state["samples"][0] + 1])
    if state["samples"][0] * T < params.warmup_s:
        return None
    return _diagnose(state, gravity_nm, params, limits)


def _floats(values) -> list:
    """A vector as a list of floats."""
    return np.asarray(values, dtype=float).tolist()


def _diagnose(state, gravity_nm, params: FaultDetectionParams, limits: DetectionLimits):
    """(kind, joint) of the first joint with a fault's evidence, or None (see `detect_step`)."""
    n, runs = len(limits.joints), state["runs"]
    gravity = []  # the model's gravity torque, once a zero reading asks for it
    for j, joint in enumerate(limits.joints):
        implausible = abs(state["residual"][j]) > joint.residual_bound_nm
        # Where the residual is out of its bound too, a few samples of a signature confirm it.
        confirmed = params.confirm_samples if implausible else math.inf
        repeat, zero, rail, frozen, driven = (runs[k * n + j] for k in range(len(RUNS)))
        zero_run = zero >= min(confirmed, params.zero_samples)
        if zero_run and not gravity:
            gravity.extend(_floats(gravity_nm()))
        evidence = (
            rail >= params.saturation_samples,
            # A zero reading is wrong only where the joint carries the arm's weight.
            zero_run and abs(gravity[j]) >= joint.zero_gravity_nm,
            joint.signatures and repeat >= min(confirmed, params.stuck_samples),
            state["second_difference_mean"][j] > joint.noisy_nm2,
            # The count stays while the command has changed by what would turn a free rotor
            # `frozen_command_counts` counts and the net drive is more than friction holds: the
            # motor was commanded to move, and turned, unseen. Or it stays, a motor that was
            # turning fast, while the residual leaves its bound: the motor turns on, unseen (a
            # reading's fault leaves a turning motor's count moving).
            (frozen >= params.frozen_samples and driven >= params.confirm_samples)
            or (implausible and frozen >= params.confirm_samples and state["moving_rate"][j] >= limits.moving_rad_per_s),
            # Lost samples repeat in short runs (ten running at a loss of half of them: 1 in
            # 1000); a longer run is a stuck sensor's, named above once it is long enough.
            joint.signatures and repeat < params.stuck_samples / 4 and state["repeat_share"][j] > joint.dropped_share,
            implausible,
        )
        for kind, seen in zip(DETECTED_ORDER, evidence):
            if seen:
                return kind, j
    return None
