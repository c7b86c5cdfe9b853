"""The contact estimator's math with plain numbers (tactile_drake.perception.contact_estimation), and the
estimator system once its sample buffer is full.

The hand-built arm: the upper arm 0.3 m straight down from the shoulder (the origin), the forearm
0.25 m long (radius 0.03 m) at 60 degrees from it in the x-z plane, axis u = (sin 60, 0, -cos 60);
joint 1 turns about y and joint 2 about x at the shoulder, joint 3 about the upper arm's axis z,
joint 4 about y at the elbow, so a point p moves by w x (p - c) for each joint's axis w through c.
(Joints 2 and 3 let the torques tell a force across the arm's plane from none: with the plane's
two joints alone, its y part is free.)
"""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.contact_estimation import (
    ESTIMATE,
    SAMPLES_ABOVE_UPPER_LEVEL,
    estimate_after_samples,
    estimate_from_samples,
    locate_forearm_contact,
    samples_above_upper_level,
)
from tactile_drake.perception.contact_estimator import ContactEstimator, StiffnessProbeParams

ELBOW = np.array([0.0, 0.0, -0.3])
AXIS = np.array([np.sin(np.radians(60.0)), 0.0, -np.cos(np.radians(60.0))])
NORMAL = np.array([np.cos(np.radians(60.0)), 0.0, np.sin(np.radians(60.0))])  # across the forearm, in the plane
LENGTH_M, RADIUS_M = 0.25, 0.03
X, Y, Z = np.eye(3)


def jacobian(distance_m):
    p = ELBOW + distance_m * AXIS
    return np.column_stack([np.cross(Y, p), np.cross(X, p), np.cross(Z, p), np.cross(Y, p - ELBOW)])


def locate(external_torque_nm):
    return locate_forearm_contact(np.asarray(external_torque_nm), jacobian(0.0), jacobian(1.0), ELBOW, ELBOW + LENGTH_M * AXIS, LENGTH_M, RADIUS_M)


def test_a_force_across_the_forearm_is_located_at_its_distance():
    """2 N along n = (0.5, 0, 0.866) at 0.12 m from the elbow: the point is (0.1039, 0, -0.36), so
    tau = J^T F = (-0.54, 0, 0, -0.24) (the shoulder's lever 0.3 x 0.5 + 0.12 = 0.27 m, the elbow's
    0.12 m). Back come d = 0.12 m, F = (1, 0, 1.732) N, the contact point the radius off the axis
    against the force, (0.1039 - 0.015, 0, -0.36 - 0.026) = (0.0889, 0, -0.3860), the Jacobian
    there, a zero residual, on the side."""
    np.testing.assert_allclose(jacobian(0.12).T @ (2.0 * NORMAL), [-0.54, 0.0, 0.0, -0.24], atol=1e-12)
    contact = locate([-0.54, 0.0, 0.0, -0.24])
    assert contact.distance_m == pytest.approx(0.12, abs=1e-12)
    np.testing.assert_allclose(contact.force_n, [1.0, 0.0, np.sqrt(3.0)], atol=1e-12)
    np.testing.assert_allclose(contact.point_m, [0.12 * AXIS[0] - 0.015, 0.0, -0.36 - 0.015 * np.sqrt(3.0)], atol=1e-12)
    np.testing.assert_allclose(contact.jacobian, jacobian(0.12), atol=1e-12)
    assert contact.residual < 1e-9
    assert not contact.on_tip


def test_a_force_pushing_the_tip_back_is_on_the_tip():
    """F = (-0.3, 0, 1) N at the tip pushes it back along the axis (F . u = -0.76 N) and across:
    the side model stops at the end, and the tip model takes it: d = 0.25 m and F as it is. The
    same torques with F = (-0.5, 0, -1) N, which pulls the tip on (F . u = +0.07 N), stay on the
    side, at the end."""
    contact = locate(jacobian(LENGTH_M).T @ [-0.3, 0.0, 1.0])
    assert contact.on_tip and contact.distance_m == LENGTH_M
    np.testing.assert_allclose(contact.force_n, [-0.3, 0.0, 1.0], atol=1e-12)
    pulled = locate(jacobian(LENGTH_M).T @ [-0.5, 0.0, -1.0])
    assert not pulled.on_tip
    assert pulled.distance_m == pytest.approx(LENGTH_M)


@pytest.mark.parametrize(
    "distance_m, resisting_nm, residual, on_tip, count",
    [
        (0.1, 0.31, 0.05, False, 3),  # past F_hi x lever = 3 N x 0.1 m = 0.3 Nm, plausible: 2 + 1
        (0.1, 0.29, 0.05, False, 0),  # under the upper level
        (0.1, 0.31, 0.25, False, 0),  # a poor fit (residual 0.2 or more)
        (0.005, 0.31, 0.05, False, 0),  # within 10 mm of the elbow
        (0.248, 0.31, 0.05, False, 0),  # within 5 mm of the 0.25 m forearm's end, on its side
        (0.25, 0.31, 0.05, True, 3),  # on the rounded tip
    ],
)
def test_samples_above_the_upper_level_are_counted_in_a_row(distance_m, resisting_nm, residual, on_tip, count):
    """Two samples counted so far, a third with a 0.1 m lever: counted on, or the run broken."""
    assert samples_above_upper_level(2, distance_m, resisting_nm, 0.1, residual, on_tip, LENGTH_M, 3.0) == count


# The probe's joint (the elbow) at 0.1 m from the contact; the arm's joints' moment arms along the
# force (0, 0, 1) are (0.2 + d, 0, 0, d), (0.3, 0, 0, 0.1) at d = 0.1 m. With joint stiffnesses
# (900, -, -, 100) Nm/rad the arm's own stiffness is 1 / (0.3^2 / 900 + 0.1^2 / 100) = 5000 N/m;
# an object of k_o = 10000/3 = 3333.3 N/m in series with it gives k_i = 1 / (0.0003 + 0.0002) =
# 2000 N/m, so the elbow turns d_theta = d_tau / (k_i P_C^2) = d_tau / 20 rad per Nm.
PARAMS = StiffnessProbeParams(joint=3, joint_stiffness_nm_per_rad=np.array([900.0, 1.0, 1.0, 100.0]))
TORQUE_NM = np.arange(0.0, 0.351, 0.001)  # a rise through 1-3 N (0.1-0.3 Nm) and on to 3.5 N
ANGLE_RAD = TORQUE_NM / 20.0


def probe_jacobian(distance_m):
    J = np.zeros((3, 4))
    J[2] = [0.2 + distance_m, 0.0, 0.0, distance_m]
    return J


def test_the_stiffness_from_a_rise_of_known_series_stiffness():
    """Between the levels 0.1 and 0.3 Nm: d_tau = 0.2 Nm, d_theta = 0.01 rad, k_i = d_tau /
    (P_C^2 d_theta) = 2000 N/m, k_r = 5000 N/m, k_o = k_r k_i / (k_r - k_i) = 3333.3 N/m,
    dangerous (over 1776 N/m); a linear law, F = k_o delta (n = 1, c = k_o)."""
    result = estimate_from_samples(ANGLE_RAD, TORQUE_NM, 0.1, np.array([0.3, 0.0, 0.0, 0.1]), PARAMS, RADIUS_M)
    assert result["delta_tau_nm"] == pytest.approx(0.2, rel=1e-12)
    assert result["delta_theta_rad"] == pytest.approx(0.01, rel=1e-9)
    assert result["total_stiffness_n_per_m"] == pytest.approx(2000.0, rel=1e-9)
    assert result["arm_stiffness_n_per_m"] == pytest.approx(5000.0, rel=1e-12)
    assert result["object_stiffness_n_per_m"] == pytest.approx(10000.0 / 3.0, rel=1e-9)
    assert result["dangerous"] == 1.0
    assert result["contact_law_exponent"] == pytest.approx(1.0, abs=1e-4)
    assert result["contact_law_coefficient"] == pytest.approx(10000.0 / 3.0, rel=1e-4)


def _rise_rows(total_stiffness_n_per_m, shoulder_offset_nm=0.0, top_n=3.5, turn_sign=1.0):
    """A probe's samples on the hand-built arm: the force along NORMAL at 0.12 m rising from 0 to
    `top_n` in 1 mN steps, every joint's torque J(0.12)^T F n (-0.27 F, 0, 0, -0.12 F) with the
    shoulder's read `shoulder_offset_nm` off (a sensor's non-linearity under the arm's weight),
    the elbow turning d_theta = d_tau / (k_i P_C^2)."""
    force = np.arange(0.0, top_n + 1e-9, 0.001)
    torques = np.outer(force, jacobian(0.12).T @ NORMAL) + np.array([shoulder_offset_nm, 0.0, 0.0, 0.0])
    resisting = 0.12 * force
    angles = turn_sign * resisting / (total_stiffness_n_per_m * 0.12**2)
    return np.column_stack([angles, resisting, np.full_like(force, 0.12), np.full_like(force, 0.12), torques])


HAND_BUILT_FOREARM = (jacobian(0.0), jacobian(1.0), ELBOW, ELBOW + LENGTH_M * AXIS, LENGTH_M, RADIUS_M)
# (900, -, -, 100) Nm/rad along NORMAL at 0.12 m: 1 / k_r = 0.27^2 / 900 + 0.12^2 / 100 = 2.25e-4,
# k_r = 4444.4 N/m; a total stiffness of 2000 N/m leaves k_o = 1 / (5e-4 - 2.25e-4) = 3636.4 N/m.
HAND_BUILT_PARAMS = StiffnessProbeParams(joint=3, joint_stiffness_nm_per_rad=np.array([900.0, 1.0, 1.0, 100.0]))
WEIGHTS = 1.0 / np.array([12.5, 10.5, 4.5, 4.5])


@pytest.mark.parametrize("turn_sign", [1.0, -1.0])
def test_the_estimate_is_made_after_enough_samples_past_the_upper_level(turn_sign):
    """Under SAMPLES_ABOVE_UPPER_LEVEL (5) in a row, none; at 5, the ESTIMATE vector: done, P_C
    0.12 m, k_r 4444.4 N/m, k_o 3636.4 N/m (its relative standard error 1.7 %: measured, not a
    bound), the contact point the radius off the axis against the force, whichever way the
    measuring joint turns as it presses in."""
    rows = _rise_rows(2000.0, turn_sign=turn_sign)
    args = (rows, HAND_BUILT_FOREARM, HAND_BUILT_PARAMS, RADIUS_M, WEIGHTS)
    assert SAMPLES_ABOVE_UPPER_LEVEL == 5
    assert estimate_after_samples(4, *args) is None
    estimate = estimate_after_samples(5, *args)
    assert estimate.shape == (ESTIMATE.size,)
    assert estimate[ESTIMATE["done"]] == 1.0
    assert estimate[ESTIMATE["contact_distance_m"]] == pytest.approx(0.12, abs=1e-9)
    assert estimate[ESTIMATE["arm_stiffness_n_per_m"]] == pytest.approx(40000.0 / 9.0, rel=1e-6)
    assert estimate[ESTIMATE["object_stiffness_n_per_m"]] == pytest.approx(1.0 / 2.75e-4, rel=1e-6)
    assert estimate[ESTIMATE["stiffness_lower_bound"]] == 0.0
    point = ELBOW + 0.12 * AXIS - RADIUS_M * NORMAL
    np.testing.assert_allclose(estimate[ESTIMATE["contact_point_x_m"] : ESTIMATE["contact_point_z_m"] + 1], point, atol=1e-9)


def test_the_contact_is_placed_by_the_torques_increments_not_their_offsets():
    """The shoulder's torque read 0.03 Nm off throughout: its absolute torques put the contact at
    d = 0.3 cos(60) tau_4 / (tau_1 - tau_4) with tau_1 = -0.27 F - 0.03, at 3 N 0.15 x 0.36 /
    0.48 = 0.1125 m (planar_contact_distance_m), 7.5 mm in, and k_i as 1 / P_C^2 14 % high; the
    increments over the window have no offset, and the estimate keeps 0.12 m and k_o 3636.4 N/m."""
    from tactile_drake.perception.contact_localization import planar_contact_distance_m

    assert planar_contact_distance_m(-0.27 * 3.0 - 0.03, -0.36, np.radians(60.0), 0.3) == pytest.approx(0.1125, abs=1e-12)
    estimate = estimate_after_samples(5, _rise_rows(2000.0, shoulder_offset_nm=-0.03), HAND_BUILT_FOREARM, HAND_BUILT_PARAMS, RADIUS_M, WEIGHTS)
    assert estimate[ESTIMATE["contact_distance_m"]] == pytest.approx(0.12, abs=1e-9)
    assert estimate[ESTIMATE["object_stiffness_n_per_m"]] == pytest.approx(1.0 / 2.75e-4, rel=1e-6)


def test_an_object_too_stiff_to_resolve_is_a_dangerous_lower_bound():
    """A total stiffness of 4400 N/m against k_r = 4444.4: c_o = 1/4400 - 9/40000 = 2.27e-6 m/N,
    under the arm model's own uncertainty (1.5 % of 2.25e-4 m/N, 3.4e-6): a lower bound,
    1 / (c_o + 2 sigma), sigma that and the measurement's small part in quadrature, so about
    110 kN/m, below any truth the measurement allows; dangerous."""
    estimate = estimate_after_samples(5, _rise_rows(4400.0), HAND_BUILT_FOREARM, HAND_BUILT_PARAMS, RADIUS_M, WEIGHTS)
    assert estimate[ESTIMATE["stiffness_lower_bound"]] == 1.0
    assert estimate[ESTIMATE["dangerous"]] == 1.0
    c_o = 1.0 / 4400.0 - 9.0 / 40000.0
    arm_sigma = HAND_BUILT_PARAMS.arm_stiffness_relative_sigma * 9.0 / 40000.0
    assert arm_sigma == pytest.approx(3.375e-6)
    bound = estimate[ESTIMATE["object_stiffness_n_per_m"]]
    # the measurement's part is at most 1 % of 1/k_i: between the arm's sigma alone and both
    assert 1.0 / (c_o + 2.0 * np.hypot(arm_sigma, 0.01 / 4400.0)) < bound < 1.0 / (c_o + 2.0 * arm_sigma)
    assert estimate[ESTIMATE["contact_law_exponent"]] == 0.0  # no law: the indentation is F / bound


def test_an_estimate_needs_both_levels():
    """A rise that stops at 2.5 N never reaches the upper level, 3 N (0.36 Nm): no estimate."""
    assert estimate_after_samples(5, _rise_rows(2000.0, top_n=2.5), HAND_BUILT_FOREARM, HAND_BUILT_PARAMS, RADIUS_M, WEIGHTS) is None


class ThreeSampleEstimator(ContactEstimator):
    """The estimator with room for three samples, so that its buffer fills in three ticks."""

    CAPACITY = 3


def test_a_full_sample_buffer_still_tracks_the_contact():
    """The buffer full after the ticks at 0, 1 and 2 ms (1 N at 0.1 m across the forearm, under
    the upper level), the contact moves to 2 N at 0.15 m: the running force, direction and
    distance follow it (before, the update returned early and held the first contact's), and no
    sample is added."""
    model = ArmModel("tsetserukou")
    link = np.array([0.5, 0.0, 0.0, 0.8])
    elbow, tip = model.forearm_line_m(link)
    normal = np.cross(Y, tip - elbow)
    normal /= np.linalg.norm(normal)

    def torque_nm(force_n, distance_m):
        return model.forearm_point_jacobian(link, distance_m)[1].T @ (force_n * normal)

    builder = DiagramBuilder()
    params = StiffnessProbeParams(joint=3, joint_stiffness_nm_per_rad=np.array([100.0, 100.0, 100.0, 100.0]))
    estimator = builder.AddSystem(ThreeSampleEstimator(model, params))
    sources = {}
    for name, value in (("motor_angles_rad", link), ("external_torque_nm", torque_nm(1.0, 0.1)), ("link_angles_rad", link), ("contact", [1.0])):
        sources[name] = builder.AddSystem(ConstantVectorSource(np.asarray(value, dtype=float)))
        builder.Connect(sources[name].get_output_port(), estimator.GetInputPort(name))
    simulator = Simulator(builder.Build())
    context = estimator.GetMyContextFromRoot(simulator.get_context())
    simulator.AdvanceTo(0.0025)
    assert len(context.get_abstract_state(0).get_value()["samples"]) == 3
    assert estimator.GetOutputPort("contact_force_n").Eval(context)[0] == pytest.approx(1.0, rel=1e-6)
    source = sources["external_torque_nm"]
    source.get_mutable_source_value(source.GetMyContextFromRoot(simulator.get_mutable_context())).set_value(torque_nm(2.0, 0.15))
    simulator.AdvanceTo(0.0045)
    assert estimator.GetOutputPort("contact_force_n").Eval(context)[0] == pytest.approx(2.0, rel=1e-6)
    assert estimator.GetOutputPort("contact_distance_m").Eval(context)[0] == pytest.approx(0.15, abs=1e-6)
    np.testing.assert_allclose(estimator.GetOutputPort("push_direction").Eval(context), normal, atol=1e-6)
    assert len(context.get_abstract_state(0).get_value()["samples"]) == 3
    assert estimator.GetOutputPort("estimate").Eval(context)[ESTIMATE["done"]] == 0.0
