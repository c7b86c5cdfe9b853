"""Contact point, object stiffness and danger class from a stiffness probe (seed 000 III-B)."""

import dataclasses

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from tactile_drake.arm_model import ArmModel
from tactile_drake.contact_localization import force_at_point, is_tip_contact, locate_on_link
from tactile_drake.contact_probe import STIFFNESS_WINDOW_N
from tactile_drake.materials import DANGER_THRESHOLD_N_PER_M
from tactile_drake.stiffness import (
    angle_at_torque,
    arm_contact_stiffness_n_per_m,
    fit_contact_law,
    indentation_m,
    law_through_secant,
    object_stiffness_n_per_m,
    total_stiffness_n_per_m,
)
from tactile_drake.systems.abstract_state import AppendOnlyRows, ReplacedEntries

# The estimate vector.
ESTIMATE_FIELDS = (
    "done",  # 1 once the torque has passed the upper level and the estimate is made
    "contact_distance_m",  # P_C: from the elbow along the forearm
    "contact_point_x_m",
    "contact_point_y_m",
    "contact_point_z_m",  # the contact point on the forearm's surface, world frame
    "total_stiffness_n_per_m",  # k_i, eq. (4)
    "arm_stiffness_n_per_m",  # k_r at this contact
    "object_stiffness_n_per_m",  # k_o, eq. (6)
    "dangerous",  # 1 if k_o >= the danger threshold
    "delta_theta_rad",
    "delta_tau_nm",
    "contact_law_coefficient",  # c of F = c delta^n (N/m^n), 0 without a fit
    "contact_law_exponent",  # n
)
ESTIMATE = {name: i for i, name in enumerate(ESTIMATE_FIELDS)}


def indentation_from_estimate_m(force_n, estimate) -> float:
    """How far the object is pressed in at `force_n` (N), by the estimate's fitted contact law
    F = c delta^n, else F / k_o; 0 for a rigid object or before the estimate."""
    c, n = estimate[ESTIMATE["contact_law_coefficient"]], estimate[ESTIMATE["contact_law_exponent"]]
    if c > 0 and n > 0:
        return indentation_m(force_n, c, n)
    k_o = estimate[ESTIMATE["object_stiffness_n_per_m"]]
    return force_n / k_o if np.isfinite(k_o) and k_o > 0 else 0.0


@dataclasses.dataclass(frozen=True)
class StiffnessProbeParams:
    """How the estimator measures (seed 000 eqs. 2-6)."""

    joint: int  # the joint whose motor angle and torque give d_theta and d_tau (3: the elbow)
    joint_stiffness_nm_per_rad: np.ndarray  # per joint, see arm_contact_stiffness_n_per_m
    force_window_n: tuple = STIFFNESS_WINDOW_N  # the two force levels; torque levels are F * P_C
    level_half_width_fraction: float = 0.15  # fit window around each level, fraction of d_tau
    arm_stiffness_scale: float = 1.0  # k_r = scale * model k_r; calibrated on aluminium
    danger_threshold_n_per_m: float = DANGER_THRESHOLD_N_PER_M


def estimate_from_samples(motor_angle_rad, resisting_torque_nm, distance_m, moment_arms_m, params: StiffnessProbeParams, half_thickness_m):
    """Eqs. (2)-(6) on one rise of torque: d_theta and d_tau between the torque levels F * P_C,
    k_i (eq. 4), k_r from the arm's model scaled by its aluminium calibration, k_o (eq. 6).

    The measuring joint's lever is its moment arm along the force, |J_j^T n|: P_C for a force
    normal to the link (the seed's case), less for an oblique force on the rounded tip, where
    the joint's turn moves the contact along n by lever * d_theta and d_tau = lever * d_F.
    Returns a dict of ESTIMATE fields (without the contact point), or None if a level is missed."""
    lever = abs(float(moment_arms_m[params.joint]))
    lo, hi = (f * lever for f in params.force_window_n)
    half_width = params.level_half_width_fraction * (hi - lo)
    theta_lo = angle_at_torque(motor_angle_rad, resisting_torque_nm, lo, half_width)
    theta_hi = angle_at_torque(motor_angle_rad, resisting_torque_nm, hi, half_width)
    if theta_lo is None or theta_hi is None:
        return None
    delta_theta, delta_tau = abs(theta_hi - theta_lo), hi - lo
    k_i = total_stiffness_n_per_m(delta_tau, delta_theta, lever, half_thickness_m)
    k_r = params.arm_stiffness_scale * arm_contact_stiffness_n_per_m(moment_arms_m, params.joint_stiffness_nm_per_rad)
    k_o = float(object_stiffness_n_per_m(k_i, k_r))
    # The contact law's exponent from the whole rise, its coefficient through the secant k_o.
    law = fit_contact_law(motor_angle_rad, np.asarray(resisting_torque_nm) / lever, lever, k_r)
    exponent = law[1] if law and np.isfinite(k_o) else 0.0
    return {
        "contact_law_coefficient": law_through_secant(k_o, exponent, params.force_window_n) if exponent else 0.0,
        "contact_law_exponent": exponent,
        "contact_distance_m": distance_m,
        "total_stiffness_n_per_m": k_i,
        "arm_stiffness_n_per_m": k_r,
        "object_stiffness_n_per_m": k_o,
        "dangerous": float(k_o >= params.danger_threshold_n_per_m),
        "delta_theta_rad": delta_theta,
        "delta_tau_nm": delta_tau,
    }


class ContactEstimator(LeafSystem):
    """Locates a forearm contact by torque ratio (on its side, or on its rounded tip where
    `is_tip_contact` says so) and measures the object's stiffness while the arm pushes into it
    at constant velocity (seed 000 section III-B, eqs. 2-6), then classes it safe or dangerous.
    From the gravity observer's contact flag on, it records the motor angle of the measuring
    joint and the external torques; once the resisting torque passes the upper level
    F_hi * lever (P_C for a force normal to the link) it localises the contact
    (`locate_on_link`), reads d_theta and d_tau between the two levels and computes k_i, k_r and
    k_o. P_C is the median of the running estimates while the
    torque is inside the window (robust against the impact's transient). It sees encoder angles and
    observer estimates only.

    Input ports:
        motor_angles_rad: the motor encoders.
        external_torque_nm: from the gravity observer.
        link_angles_rad: the observer's estimate theta_m - tau / k_s.
        contact: the observer's contact flag.
        measure (optional, unconnected means always): 1 while the arm probes; samples for the
            stiffness are kept only then, while the localisation runs whenever the flag is up.
    Output ports:
        estimate: the ESTIMATE_FIELDS vector (zeros until done).
        contact_distance_m: the running torque-ratio estimate of P_C (0 without contact; the
            forearm's length for a contact on its rounded tip, whose centre is the axis's end).
        push_direction: the running direction of the contact force on the arm.
        contact_force_n: the running magnitude of that force (0 without contact), newtons.
    """

    def __init__(self, arm_model: ArmModel, params: StiffnessProbeParams, period_s: float = 0.001):
        super().__init__()
        arm = arm_model.arm
        n = arm.num_joints
        self._model = arm_model
        self._params = params
        self._length = arm.params.forearm_length_m
        self._radius = arm.params.forearm_radius_m
        self._weights = 1.0 / arm.params.sensor_full_scale_nm
        self._angles_port = self.DeclareVectorInputPort("motor_angles_rad", n)
        self._external_port = self.DeclareVectorInputPort("external_torque_nm", n)
        self._link_port = self.DeclareVectorInputPort("link_angles_rad", n)
        self._contact_port = self.DeclareVectorInputPort("contact", 1)
        self._measure_port = self.DeclareVectorInputPort("measure", 1)
        self._state = self.DeclareAbstractState(AbstractValue.Make(self._empty()))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort("estimate", len(ESTIMATE_FIELDS), self._calc_estimate, {self.abstract_state_ticket(self._state)})
        self.DeclareVectorOutputPort("contact_distance_m", 1, self._calc_distance, {self.abstract_state_ticket(self._state)})
        self.DeclareVectorOutputPort("push_direction", 3, self._calc_push, {self.abstract_state_ticket(self._state)})
        self.DeclareVectorOutputPort("contact_force_n", 1, self._calc_force, {self.abstract_state_ticket(self._state)})

    # Samples kept from the first contact flag on (at 1 kHz, 20 s of contact).
    CAPACITY = 20000

    @classmethod
    def _empty(cls):
        return ReplacedEntries(
            # motor angle, resisting torque, P_C, the joint's lever; O(1) to copy (abstract_state.py)
            samples=AppendOnlyRows(cls.CAPACITY, 4),
            above=0,
            estimate=np.zeros(len(ESTIMATE_FIELDS)),
            distance=0.0,
            push=np.zeros(3),
            force_n=0.0,
        )

    def locate(self, external_torque_nm, link_angles_rad):
        """(P_C, force on the arm, contact point on the surface, J at P_C, relative residual,
        whether on the rounded tip) from the external torques. On the tip (`is_tip_contact`) P_C
        is the forearm's length, the tip's centre, and the force is free in direction."""
        _, J0 = self._model.forearm_point_jacobian(link_angles_rad, 0.0)
        _, J1 = self._model.forearm_point_jacobian(link_angles_rad, 1.0)
        elbow, tip = self._model.forearm_line_m(link_angles_rad)
        axis = (tip - elbow) / np.linalg.norm(tip - elbow)
        d, force, residual = locate_on_link(external_torque_nm, J0, J1, axis, self._length, self._weights)
        on_tip = False
        if d >= self._length - 1e-3:
            J_tip = J0 + self._length * (J1 - J0)
            tip_force, tip_residual = force_at_point(external_torque_nm, J_tip, self._weights)
            if is_tip_contact(d, tip_force, axis, self._length):
                d, force, residual, on_tip = self._length, tip_force, tip_residual, True
        direction = force / max(np.linalg.norm(force), 1e-12)
        # The force pushes the arm away from the object: the object lies on the other side.
        point = elbow + d * axis - self._radius * direction
        return d, force, point, J0 + d * (J1 - J0), residual, on_tip

    def _update(self, context, state):
        memory = ReplacedEntries(context.get_abstract_state(0).get_value())
        if not self._contact_port.Eval(context)[0]:
            if memory["force_n"]:
                memory["force_n"] = 0.0
                state.get_mutable_abstract_state(0).set_value(memory)
            return
        j = self._params.joint
        external = self._external_port.Eval(context)
        link = self._link_port.Eval(context)
        d, force, point, J, residual, on_tip = self.locate(external, link)
        memory["push"] = force / max(np.linalg.norm(force), 1e-12)
        memory["force_n"] = float(np.linalg.norm(force))
        if memory["estimate"][ESTIMATE["done"]] or not self._measuring(context):
            # Done or not measuring: keep tracking the contact's distance and direction.
            memory["distance"] = d
            state.get_mutable_abstract_state(0).set_value(memory)
            return
        if memory["samples"].full:
            return
        # The push on the measuring joint resists its motion: its size is |tau_ext,j|.
        lever = abs(float(J[:, j] @ memory["push"]))  # P_C for a force normal to the link
        resisting = abs(external[j])
        memory.update(samples=memory["samples"].append((self._angles_port.Eval(context)[j], resisting, d, lever)), distance=d)
        lo, hi = self._params.force_window_n
        # Past the upper level for a few samples in a row, with a plausible, well-fitting contact.
        plausible = (0.01 < d < self._length - 0.005 or on_tip) and residual < 0.2
        memory["above"] = memory["above"] + 1 if plausible and resisting >= hi * lever else 0
        if memory["above"] >= 5:
            angles, resisting, distances, levers = memory["samples"].rows().T
            window = (resisting >= lo * levers) & (resisting <= hi * levers)
            d = float(np.median(distances[window])) if window.any() else d
            _, J = self._model.forearm_point_jacobian(link, d)
            moment_arms = J.T @ (force / max(np.linalg.norm(force), 1e-12))
            result = estimate_from_samples(angles, resisting, d, moment_arms, self._params, self._radius)
            if result is not None:
                estimate = np.zeros(len(ESTIMATE_FIELDS))
                for name, value in result.items():
                    estimate[ESTIMATE[name]] = value
                estimate[ESTIMATE["contact_point_x_m"] : ESTIMATE["contact_point_z_m"] + 1] = point
                estimate[ESTIMATE["done"]] = 1.0
                memory["estimate"] = estimate
        state.get_mutable_abstract_state(0).set_value(memory)

    def _calc_estimate(self, context, output):
        output.SetFromVector(context.get_abstract_state(0).get_value()["estimate"])

    def _calc_push(self, context, output):
        output.SetFromVector(context.get_abstract_state(0).get_value()["push"])

    def _measuring(self, context) -> bool:
        return not self._measure_port.HasValue(context) or bool(self._measure_port.Eval(context)[0])

    def _calc_force(self, context, output):
        output.SetFromVector([context.get_abstract_state(0).get_value()["force_n"]])

    def _calc_distance(self, context, output):
        output.SetFromVector([context.get_abstract_state(0).get_value()["distance"]])
