"""Minimum impedance control (seed 001 eq. 3.6): the joint torques of a task-space impedance with
the arm's own inertia, on a model of the arm and its friction, without a force sensor. Plain
functions of numbers; minimum_impedance_controller.py is the LeafSystem round them.

Derivation (eq. 3.6 as printed lost a symbol). The arm: H qdd + C qd + G + D = tau + J' F_e
(eq. 3.4); the tip: Xdd = J qdd + Jdot qd (from eq. 3.5). Asking Xdd = Xdd_o + M^-1 (F_e +
K (X_o - X) + B (Xd_o - Xd)) and solving for tau:

    tau = G + C qd + D + H J^-1 (Xdd_o - Jdot qd) - J' F_e
          + H J^-1 M^-1 [F_e + K (X_o - X) + B (Xd_o - Xd)].

The printed "- H J^-1 q_dd" is this - H J^-1 Jdot qd. With M the arm's own apparent inertia,
M = J^-T H J^-1, H J^-1 M^-1 = J': the force terms cancel (no force sensor is needed, as the
seed says) and

    tau = G + C qd + D - H J^-1 Jdot qd + H J^-1 Xdd_o + J' [K (X_o - X) + B (Xd_o - Xd)].

The seed's impedance (eq. 3.3) has no Xdd_o, so its law has no feed-forward H J^-1 Xdd_o: at
K = 5 N/m the tip then lags a moving target by centimetres. `acceleration_feedforward` chooses.

Two laws by name (`law_gains`): "printed" is eq. 3.3/3.6 as the seed prints them, no Xdd_o
feed-forward and the friction D(qd) on the measured rates; "corrected" is ours, the target's
acceleration fed forward and the friction on the desired rates J^-1 Xd_o. The second tracks (the
measured rates stick at low speed, so friction fed forward on them breaks away late), but a
blocked arm keeps receiving about S per joint from it, which pushes on the block whatever K is.
"""

import dataclasses

import numpy as np

from tactile_drake.control.wam_dynamics import WamModel, tip_bias_acceleration, tip_jacobian, tip_position_m
from tactile_drake.hardware.friction import FRICTION_BAND_RAD_PER_S, friction_torque_nm

# Where the friction feed-forward takes its rates from.
FRICTION_ON_DESIRED = "desired"  # qd_d = J^-1 Xd_o: tracks (the seed's model-based idea)
FRICTION_ON_MEASURED = "measured"  # the encoders' rates: the joints stick at low speed
NO_FRICTION = "none"
FRICTION_SOURCES = (FRICTION_ON_DESIRED, FRICTION_ON_MEASURED, NO_FRICTION)


# The laws by name: (acceleration feed-forward, the friction feed-forward's rates).
LAWS = {"printed": (False, FRICTION_ON_MEASURED), "corrected": (True, FRICTION_ON_DESIRED)}


@dataclasses.dataclass(frozen=True)
class ImpedanceGains:
    stiffness_n_per_m: float = 5.0  # K, diagonal (the seed's Fig. 3)
    damping_n_s_per_m: float = 1.5  # B, diagonal
    acceleration_feedforward: bool = True  # H J^-1 Xdd_o
    friction_source: str = FRICTION_ON_DESIRED


def law_gains(law: str, stiffness_n_per_m: float, damping_n_s_per_m: float, acceleration_feedforward: bool | None = None, friction_source: str | None = None) -> ImpedanceGains:
    """The gains of the named law (LAWS), with either of its choices overridden where given."""
    if law not in LAWS:
        raise ValueError(f"unknown law {law!r}; expected one of {', '.join(LAWS)}")
    feedforward, source = LAWS[law]
    return ImpedanceGains(
        stiffness_n_per_m,
        damping_n_s_per_m,
        feedforward if acceleration_feedforward is None else acceleration_feedforward,
        source if friction_source is None else friction_source,
    )


@dataclasses.dataclass(frozen=True)
class FrictionModel:
    viscous_nm_s_per_rad: np.ndarray
    coulomb_nm: np.ndarray
    band_rad_per_s: float = FRICTION_BAND_RAD_PER_S


def torque_components_nm(model: WamModel, friction: FrictionModel, gains: ImpedanceGains, q, qd, X_o, Xd_o, Xdd_o) -> dict:
    """The terms of the law above at joint angles q and rates qd (the encoders') for the target
    X_o, Xd_o, Xdd_o (m, m/s, m/s^2): {"gravity", "friction", "dynamics", "pd"}, each per joint
    (N m); their sum is the torque to apply."""
    J = tip_jacobian(q, model.geometry)
    X, Xd = tip_position_m(q, model.geometry), J @ qd
    H, Cqd, G = model.terms(q, qd)
    accel = -tip_bias_acceleration(q, qd, model.geometry)
    if gains.acceleration_feedforward:
        accel = accel + np.asarray(Xdd_o)
    dynamics = Cqd + H @ np.linalg.solve(J, accel)
    pd = J.T @ (gains.stiffness_n_per_m * (np.asarray(X_o) - X) + gains.damping_n_s_per_m * (np.asarray(Xd_o) - Xd))
    if gains.friction_source == FRICTION_ON_DESIRED:
        rates = np.linalg.solve(J, Xd_o)
    elif gains.friction_source == FRICTION_ON_MEASURED:
        rates = np.asarray(qd)
    else:
        rates = None
    fric = np.zeros(3) if rates is None else friction_torque_nm(rates, friction.viscous_nm_s_per_rad, friction.coulomb_nm, friction.band_rad_per_s)
    return {"gravity": G, "friction": fric, "dynamics": dynamics, "pd": pd}


def minimum_impedance_torque_nm(model, friction, gains, q, qd, X_o, Xd_o, Xdd_o) -> np.ndarray:
    """Seed eq. 3.6 with M the arm's own inertia (module docstring), N m per joint."""
    return sum(torque_components_nm(model, friction, gains, q, qd, X_o, Xd_o, Xdd_o).values())


def inverse_kinematics_rad(X_m, geometry, elbow_up: bool = True) -> np.ndarray:
    """Joint angles [yaw, pitch, elbow] that put the cap's centre at X_m; the elbow bent down
    (theta3 < 0) with `elbow_up` the upper arm above the line shoulder-tip. ValueError out of
    reach."""
    l2, l3 = geometry.upper_arm_length_m, geometry.forearm_length_m
    x, y, z = X_m
    theta1 = np.arctan2(y, x)
    rho = np.hypot(x, y)
    r2 = rho**2 + z**2
    c3 = (r2 - l2**2 - l3**2) / (2.0 * l2 * l3)
    if not -1.0 <= c3 <= 1.0:
        raise ValueError(f"target {np.round(X_m, 3).tolist()} m is out of the arm's reach")
    theta3 = -np.arccos(c3) if elbow_up else np.arccos(c3)
    theta2 = np.arctan2(z, rho) - np.arctan2(l3 * np.sin(theta3), l2 + l3 * np.cos(theta3))
    return np.array([theta1, theta2, theta3])


def joint_reference(q, X_o, Xd_o, Xdd_o, geometry):
    """The joint-space reference of a task-space target for the stiff controllers:
    (q_d, qd_d, qdd_d), q_d by inverse kinematics on the branch of the current q."""
    q_d = inverse_kinematics_rad(X_o, geometry, elbow_up=q[2] <= 0.0)
    J = tip_jacobian(q_d, geometry)
    qd_d = np.linalg.solve(J, Xd_o)
    qdd_d = np.linalg.solve(J, np.asarray(Xdd_o) - tip_bias_acceleration(q_d, qd_d, geometry))
    return q_d, qd_d, qdd_d
