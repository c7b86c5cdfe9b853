"""The identification experiments on the simulated WAM (seed 001 section 3.2): the torque ramps
that give each joint's Coulomb friction, then the sinusoidal excitation whose recordings give the
base parameters. Each is a small diagram run with `simulation.simulate`; the fits are
`tactile_drake.identification.regression`'s."""

import dataclasses
import functools

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from tactile_drake.arms.wam import ACTIVE_JOINTS
from tactile_drake.control.minimum_impedance_controller import JointPdGravity, JointReference
from tactile_drake.control.wam_dynamics import BASE_PARAMETER_NAMES, WamModel
from tactile_drake.core.simulation import SETTLE_S, collect_log, simulate
from tactile_drake.core.station import Station, entry_in
from tactile_drake.core.wam_station import add_wam_plant, connect_actuation, set_wam_start, wam_plant_config
from tactile_drake.identification.coulomb_ramp import CoulombRamp, breakaway_torque_nm, stop_torque_nm
from tactile_drake.identification.regression import (
    MeasurementNoise,
    coulomb_from_ramps,
    differentiate,
    excitation_rad,
    least_squares,
    stacked_regression,
)

# The stiff joint PD that holds joints during the ramps and drives the excitation, per controlled
# joint (N m/rad, N m s/rad).
HOLD_STIFFNESS_NM_PER_RAD = np.array([400.0, 600.0, 300.0])
HOLD_DAMPING_NM_S_PER_RAD = np.array([30.0, 40.0, 15.0])

# Ramp poses (the seed: base joint with the upper arm vertical, theta2 = 90 degrees, to lessen
# its inertia). The shoulder's and the elbow's with their link horizontal, where gravity's
# torque is at its peak and so does not change over the ramp's 2 degrees.
RAMP_POSES_RAD = (np.radians([0.0, 90.0, 0.0]), np.radians([0.0, 0.0, 0.0]), np.radians([0.0, 30.0, -30.0]))

EXCITATION_DURATION_S = 16.0
SAMPLES = 1600  # N of the seed


@dataclasses.dataclass(frozen=True)
class Identification:
    """The identified model: base parameters and Coulomb S from the excitation (noise-free and
    noisy recordings), and the ramps' Coulomb S (the seed's measurement)."""

    base_parameters: np.ndarray
    base_parameters_noisy: np.ndarray
    coulomb_nm: np.ndarray  # from the excitation's fit, noise-free
    coulomb_noisy_nm: np.ndarray
    ramp_coulomb_nm: np.ndarray  # from the ramps, read where each joint broke away (0.1 degree)
    breakaway_nm: np.ndarray  # (joint, up/down)
    ramp_coulomb_at_stop_nm: np.ndarray  # from the same ramps, read at their 2 degrees, as the seed


def _run(builder, parts, loggers: dict, duration_s: float, what: str, finished=None, settle_s: float = SETTLE_S) -> dict:
    """Builds and simulates one identification experiment: its log; KeyboardInterrupt if a signal
    stopped it, RuntimeError if it diverged."""
    station = Station(builder.Build(), parts.plant, parts.arm, parts.objects, loggers, None, {}, finished)
    status, _, context = simulate(station, duration_s, seed=0, progress=False, settle_s=settle_s)
    if status == "interrupted":
        raise KeyboardInterrupt(f"the identification's {what} was interrupted")
    if status != "ok":
        raise RuntimeError(f"the identification's {what} ended {status}")
    return collect_log(station, context)


def run_ramp(joint: int, direction: float, time_step_s: float, duration_s: float = 40.0) -> tuple:
    """One torque ramp on controlled joint `joint` (0 yaw, 1 pitch, 2 elbow), up (+1) or down:
    the torque where it broke away and where it had turned the ramp's 2 degrees (N m)."""
    builder = DiagramBuilder()
    parts = add_wam_plant(builder, wam_plant_config(time_step_s))
    pose = RAMP_POSES_RAD[joint]
    set_wam_start(parts, pose)
    ramp = builder.AddNamedSystem("coulomb_ramp", CoulombRamp(joint, direction, pose, HOLD_STIFFNESS_NM_PER_RAD, HOLD_DAMPING_NM_S_PER_RAD))
    for port in ("joint_angles_rad", "joint_velocities_rad_per_s"):
        builder.Connect(parts.encoders.GetOutputPort(port), ramp.GetInputPort(port))
    connect_actuation(builder, parts, ramp.GetOutputPort("actuation_nm"))
    port = ramp.GetOutputPort("ramp")
    loggers = {"ramp": LogVectorOutput(port, builder, time_step_s)}
    log = _run(builder, parts, loggers, duration_s, "ramp", finished=entry_in(port, 2, (1.0,)), settle_s=0.0)
    return breakaway_torque_nm(log["ramp"]), stop_torque_nm(log["ramp"])


def run_excitation(time_step_s: float, duration_s: float = EXCITATION_DURATION_S) -> dict:
    """The excitation under the stiff joint PD (with the forearm's weighed gravity only): the
    plant's state, the encoders' readings and the applied torques, every step."""
    builder = DiagramBuilder()
    parts = add_wam_plant(builder, wam_plant_config(time_step_s))
    set_wam_start(parts, excitation_rad(0.0)[0])
    reference = builder.AddNamedSystem("excitation", JointReference(excitation_rad))
    known_only = WamModel(np.zeros(len(BASE_PARAMETER_NAMES)))  # the weighed forearm's part: all that is known beforehand
    pd = builder.AddNamedSystem("joint_pd", JointPdGravity(known_only, HOLD_STIFFNESS_NM_PER_RAD, HOLD_DAMPING_NM_S_PER_RAD))
    for port in ("joint_angles_rad", "joint_velocities_rad_per_s"):
        builder.Connect(parts.encoders.GetOutputPort(port), pd.GetInputPort(port))
    builder.Connect(reference.GetOutputPort("desired_state"), pd.GetInputPort("desired_state"))
    connect_actuation(builder, parts, pd.GetOutputPort("actuation_nm"))
    ports = {"plant_state": parts.plant.get_state_output_port(), "torque_nm": pd.GetOutputPort("actuation_nm"), "encoder_angles_rad": parts.encoders.GetOutputPort("joint_angles_rad")}
    loggers = {name: LogVectorOutput(port, builder, time_step_s) for name, port in ports.items()}
    return _run(builder, parts, loggers, duration_s, "excitation")


def fit_excitation(log: dict, coulomb_nm=None, noise: MeasurementNoise | None = None, seed: int = 0, samples: int = SAMPLES) -> np.ndarray:
    """The base parameters from an excitation's recording, at `samples` instants spread over it,
    and, with `coulomb_nm` None, the Coulomb S after them (13 values).
    Noise-free: the plant's own angles and rates; the acceleration of sample k is the step's,
    (v[k+1] - v[k]) / h, which the torque logged at k drives, and the viscous friction acts on
    v[k+1] (SAP's damping is implicit).
    Noisy: encoder counts plus `noise`, rates and accelerations by a Savitzky-Golay fit, and
    noise on the torques."""
    t = log["time_s"]
    nq = log["plant_state"].shape[1] // 2
    torque = log["torque_nm"][:, ACTIVE_JOINTS]
    viscous_rates = None
    if noise is None:
        q = log["plant_state"][:, ACTIVE_JOINTS]
        qd = log["plant_state"][:, nq + ACTIVE_JOINTS]
        qdd = np.zeros_like(qd)
        qdd[:-1] = np.diff(qd, axis=0) / np.diff(t)[:, None]
        viscous_rates = np.vstack([qd[1:], qd[-1:]])
    else:
        rng = np.random.default_rng(seed)
        angles = log["encoder_angles_rad"][:, ACTIVE_JOINTS] + rng.normal(0.0, noise.angle_rad, (len(t), 3))
        q, qd, qdd = differentiate(t, angles)
        torque = torque + rng.normal(0.0, noise.torque_nm, torque.shape)
    # Skip the first and last second (the start's transient, the filter's edges).
    pick = np.linspace(np.searchsorted(t, 1.0), np.searchsorted(t, t[-1] - 1.0), samples).astype(int)
    Lambda, Pi = stacked_regression(q[pick], qd[pick], qdd[pick], torque[pick], coulomb_nm, viscous_rates=None if viscous_rates is None else viscous_rates[pick])
    return least_squares(Lambda, Pi)


@functools.lru_cache(maxsize=4)
def identify(time_step_s: float = 0.001, noise: MeasurementNoise = MeasurementNoise(), seed: int = 0) -> Identification:
    """The seed's procedure on the simulated arm: Coulomb S by ramps up and down on each joint,
    then the base parameters (and S again: see `tactile_drake.identification.regression`) from the
    excitation, noise-free and noisy. Cached per process."""
    readings = np.array([[run_ramp(j, d, time_step_s) for d in (1.0, -1.0)] for j in range(3)])  # joint, up/down, reading
    breakaway, at_stop = readings[..., 0], readings[..., 1]
    log = run_excitation(time_step_s)
    clean, noisy = fit_excitation(log), fit_excitation(log, None, noise, seed)
    n = len(BASE_PARAMETER_NAMES)
    return Identification(
        base_parameters=clean[:n],
        base_parameters_noisy=noisy[:n],
        coulomb_nm=clean[n:],
        coulomb_noisy_nm=noisy[n:],
        ramp_coulomb_nm=coulomb_from_ramps(breakaway[:, 0], breakaway[:, 1]),
        breakaway_nm=breakaway,
        ramp_coulomb_at_stop_nm=coulomb_from_ramps(at_stop[:, 0], at_stop[:, 1]),
    )


