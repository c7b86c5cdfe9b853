"""Contact point, object stiffness and danger class from a stiffness probe (seed 000 III-B)."""

import dataclasses

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from tactile_drake.base.abstract_state import AppendOnlyRows, ReplacedEntries
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.contact_estimation import (
    ESTIMATE,
    ForearmContact,
    estimate_after_samples,
    locate_forearm_contact,
    samples_above_upper_level,
)
from tactile_drake.world.contact_probe import STIFFNESS_WINDOW_N
from tactile_drake.world.materials import DANGER_THRESHOLD_N_PER_M


@dataclasses.dataclass(frozen=True)
class StiffnessProbeParams:
    """How the estimator measures (seed 000 eqs. 2-6)."""

    joint: int  # the joint whose motor angle and torque give d_theta and d_tau (3: the elbow)
    joint_stiffness_nm_per_rad: np.ndarray  # per joint, see arm_contact_stiffness_n_per_m
    force_window_n: tuple = STIFFNESS_WINDOW_N  # the two force levels; torque levels are F * P_C
    level_half_width_fraction: float = 0.15  # fit window around each level, fraction of d_tau
    arm_stiffness_scale: float = 1.0  # k_r = scale * model k_r
    danger_threshold_n_per_m: float = DANGER_THRESHOLD_N_PER_M
    # The measuring joint's torque reading's standard deviation (stiffness.torque_sigma_nm), Nm:
    # the elbow's at the seed's rating (0.05 % of 4.5 Nm, 12 bits) unless the task says otherwise.
    torque_sigma_nm: float = 0.00234
    # The arm model's k_r, its relative standard uncertainty. Against the arm's own, probed on
    # aluminium with the true lever: on the avoidance's log within 1 %; on the probe's 4 cm post
    # 0.4-3.4 % stiff from 0.18 to 0.06 m, where the post's facets (5.3 mm, 7.6 degrees) tilt the
    # force 2.15 degrees off the forearm's normal, and the axial part, which no joint in the
    # plane tells apart, loads the shoulder.
    arm_stiffness_relative_sigma: float = 0.015
    # k_o is reported where its relative standard error is at most this; a lower bound beyond.
    max_relative_error: float = 0.05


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
    observer estimates only. The math is `tactile_drake.perception.contact_estimation`'s; this system
    gathers the samples (at most CAPACITY: once they are full the contact is still tracked) and
    holds the estimate. It samples every `period_s`, the scenario's perception rate
    (`perception_rate_hz`, by default the sensors'; docs/performance.md).

    Python: it fits (the contact point by the roots of a polynomial, the stiffness by least
    squares over buffered samples), which Drake's C++ primitives do not.

    Input ports:
        motor_angles_rad: the motor encoders.
        external_torque_nm: from the gravity observer.
        link_angles_rad: the observer's estimate theta_m - tau / k_s.
        contact: the observer's contact flag.
        measure (optional, unconnected means always): 1 while the arm probes; samples for the
            stiffness are kept only then, while the localisation runs whenever the flag is up.
    Output ports:
        estimate: the ESTIMATE vector (zeros until done).
        contact_distance_m: the running torque-ratio estimate of P_C (0 without contact; the
            forearm's length for a contact on its rounded tip, whose centre is the axis's end).
        push_direction: the running direction of the contact force on the arm.
        contact_force_n: the running magnitude of that force (0 without contact), newtons.
    """

    def __init__(self, arm_model: ArmModel, params: StiffnessProbeParams, period_s: float = 0.001):
        super().__init__()
        arm = arm_model.arm
        n = self._num_joints = arm.num_joints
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
        # The estimate and the running contact (its distance, direction and force) are
        # discrete-state groups, so that Drake serves them in C++ (state output ports): no Python
        # call for each reader's evaluation. The abstract state holds the samples.
        self._outputs = {
            port: self.DeclareDiscreteState(size)
            for port, size in (("estimate", ESTIMATE.size), ("contact_distance_m", 1), ("push_direction", 3), ("contact_force_n", 1))
        }
        for port, group in self._outputs.items():
            self.DeclareStateOutputPort(port, group)

    # Samples kept from the first contact flag on (at 1 kHz, 20 s of contact).
    CAPACITY = 20000

    def _empty(self):
        return ReplacedEntries(
            # motor angle, resisting torque, P_C, the joint's lever, every joint's external torque;
            # O(1) to copy (abstract_state.py)
            samples=AppendOnlyRows(self.CAPACITY, 4 + self._num_joints),
            above=0,
        )

    def forearm(self, link_angles_rad) -> tuple:
        """(J0, J1, elbow, tip, length, radius) at these link angles: the translational Jacobians
        of the forearm's axis points 0 and 1 m from the elbow, the axis's ends, its size."""
        _, J0 = self._model.forearm_point_jacobian(link_angles_rad, 0.0)
        _, J1 = self._model.forearm_point_jacobian(link_angles_rad, 1.0)
        elbow, tip = self._model.forearm_line_m(link_angles_rad)
        return J0, J1, elbow, tip, self._length, self._radius

    def locate(self, external_torque_nm, link_angles_rad, forearm=None) -> ForearmContact:
        """The contact on the forearm from the external torques at these link angles
        (`locate_forearm_contact`: P_C, force on the arm, contact point on the surface, J at P_C,
        relative residual, whether on the rounded tip)."""
        return locate_forearm_contact(external_torque_nm, *(forearm or self.forearm(link_angles_rad)), self._weights)

    def _update(self, context, state):
        outputs = self._outputs
        if not self._contact_port.Eval(context)[0]:
            if context.get_discrete_state(outputs["contact_force_n"]).value()[0]:
                state.get_mutable_discrete_state(outputs["contact_force_n"]).SetFromVector([0.0])
            return
        j = self._params.joint
        external = self._external_port.Eval(context)
        link = self._link_port.Eval(context)
        forearm = self.forearm(link)
        d, force, point, J, residual, on_tip = self.locate(external, link, forearm)
        # The contact's distance and direction are tracked whenever the flag is up.
        force_n = float(np.linalg.norm(force))
        push = force / max(force_n, 1e-12)
        state.get_mutable_discrete_state(outputs["contact_distance_m"]).SetFromVector([d])
        state.get_mutable_discrete_state(outputs["push_direction"]).SetFromVector(push)
        state.get_mutable_discrete_state(outputs["contact_force_n"]).SetFromVector([force_n])
        # Samples for the stiffness while measuring, until the estimate is made (or the buffer is full).
        memory = ReplacedEntries(context.get_abstract_state(0).get_value())
        done = context.get_discrete_state(outputs["estimate"]).value()[ESTIMATE["done"]]
        if done or not self._measuring(context) or memory["samples"].full:
            return
        # The push on the measuring joint resists its motion: its size is |tau_ext,j|.
        lever = abs(float(J[:, j] @ push))  # P_C for a force normal to the link
        resisting = abs(external[j])
        memory["samples"] = memory["samples"].append((self._angles_port.Eval(context)[j], resisting, d, lever, *external))
        upper_n = self._params.force_window_n[1]
        memory["above"] = samples_above_upper_level(memory["above"], d, resisting, lever, residual, on_tip, self._length, upper_n)
        state.get_mutable_abstract_state(0).set_value(memory)
        estimate = estimate_after_samples(memory["above"], memory["samples"].rows(), forearm, self._params, self._radius, self._weights)
        if estimate is not None:
            state.get_mutable_discrete_state(outputs["estimate"]).SetFromVector(estimate)

    def _measuring(self, context) -> bool:
        return not self._measure_port.HasValue(context) or bool(self._measure_port.Eval(context)[0])

