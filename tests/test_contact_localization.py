"""Torque-ratio localisation and line intersection against hand-worked and constructed cases."""

import numpy as np
import pytest

from tactile_drake.arm_model import ArmModel
from tactile_drake.contact_localization import line_intersection, locate_on_link, perpendicular_basis, planar_contact_distance_m


@pytest.fixture(scope="module")
def model():
    return ArmModel()


@pytest.mark.parametrize("d_true", [0.05, 0.12, 0.19])
def test_locate_recovers_a_constructed_push(model, d_true):
    angles = np.radians([30.0, 0.0, 0.0, 30.0])
    _, J0 = model.forearm_point_jacobian(angles, 0.0)
    _, J1 = model.forearm_point_jacobian(angles, 1.0)
    elbow, tip = model.forearm_line_m(angles)
    axis = (tip - elbow) / np.linalg.norm(tip - elbow)
    force = 2.5 * perpendicular_basis(axis)[:, 0]
    _, J = model.forearm_point_jacobian(angles, d_true)
    tau = J.T @ force
    d, f, residual = locate_on_link(tau, J0, J1, axis, 0.241)
    assert d == pytest.approx(d_true, abs=2e-4)
    np.testing.assert_allclose(f, force, atol=1e-2)
    assert residual < 1e-3


def test_planar_formula_hand_worked():
    # theta_4 = 60 deg, L1 = 0.308: tau_4 = F d = 0.3 (F = 2.5 N, d = 0.12), tau_1 = F (d + L1/2) = 0.685
    assert planar_contact_distance_m(0.685, 0.3, np.radians(60), 0.308) == pytest.approx(0.12)


def test_planar_formula_agrees_with_the_general_one(model):
    angles = np.radians([0.0, 0.0, 0.0, 60.0])
    _, J0 = model.forearm_point_jacobian(angles, 0.0)
    _, J1 = model.forearm_point_jacobian(angles, 1.0)
    elbow, tip = model.forearm_line_m(angles)
    axis = (tip - elbow) / np.linalg.norm(tip - elbow)
    normal_in_plane = np.cross([0.0, 1.0, 0.0], axis)
    _, J = model.forearm_point_jacobian(angles, 0.15)
    tau = J.T @ (3.0 * normal_in_plane)
    assert abs(planar_contact_distance_m(tau[0], tau[3], angles[3], 0.308)) == pytest.approx(0.15, rel=1e-9)


def test_line_intersection_hand_worked():
    point, gap = line_intersection([0, 0, 0], [1, 0, 0], [1, -1, 0], [0, 1, 0])
    np.testing.assert_allclose(point, [1, 0, 0])
    assert gap == pytest.approx(0.0)
    point, gap = line_intersection([0, 0, 0], [1, 0, 0], [1, -1, 0.2], [0, 1, 0])
    np.testing.assert_allclose(point, [1, 0, 0.1])
    assert gap == pytest.approx(0.2)
    assert line_intersection([0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]) is None


def test_surface_point_from_lines_rolling_round_a_post():
    """A forearm (radius 0.03) rolling round a post of radius 0.04 centred at c: its axis lines
    are tangent to the circle of radius 0.07; two of them 1 degree apart meet near the tangent
    points, and the surface point lies on the post (0.04 from c) within 0.1 mm."""
    from tactile_drake.systems.line_contact_locator import surface_line, surface_point_from_lines

    c = np.array([0.2, 0.0, -0.4])
    lines = []
    for phi in np.radians([60.0, 61.0]):
        normal = np.array([np.cos(phi), 0.0, np.sin(phi)])  # from the post toward the forearm axis
        tangent = np.array([np.sin(phi), 0.0, -np.cos(phi)])
        touch = c + 0.07 * normal
        lines.append((touch - 0.1 * tangent, tangent, normal))
    (e_a, u_a, n_a), (e_b, u_b, n_b) = lines
    line_a, line_b = (surface_line(e, u, n, radius_m=0.03) for e, u, n in lines)
    point = surface_point_from_lines(line_a, line_b, length_m=0.241)
    assert np.linalg.norm(point - c) == pytest.approx(0.04, abs=1e-4)
    # lines that meet at the elbow (a swing about the joint) give no contact
    swing = surface_line(e_b, u_a, n_b, radius_m=0.03)
    assert surface_point_from_lines(swing, line_b, length_m=0.241) is None


def test_surface_lines_corrected_for_indentation():
    """A soft post pressed in by 5 mm on the first line and 2 mm on the second: the raw axis
    lines are tangent to circles 0.065 and 0.068 from the centre, so their intersection is off by
    centimetres; moved onto the undeformed surface by radius less indentation, both are tangent to
    the post (0.04) and meet on it."""
    from tactile_drake.systems.line_contact_locator import surface_line, surface_point_from_lines

    c = np.array([0.2, 0.0, -0.4])
    lines, raw = [], []
    for phi, indentation in zip(np.radians([60.0, 61.0]), (0.005, 0.002)):
        normal = np.array([np.cos(phi), 0.0, np.sin(phi)])
        tangent = np.array([np.sin(phi), 0.0, -np.cos(phi)])
        elbow = c + (0.07 - indentation) * normal - 0.1 * tangent
        lines.append(surface_line(elbow, tangent, normal, radius_m=0.03, indentation_m=indentation))
        raw.append(surface_line(elbow, tangent, normal, radius_m=0.03))
    assert np.linalg.norm(surface_point_from_lines(*lines, length_m=0.241) - c) == pytest.approx(0.04, abs=1e-4)
    uncorrected = surface_point_from_lines(*raw, length_m=0.241)
    assert uncorrected is None or abs(np.linalg.norm(uncorrected - c) - 0.04) > 0.01
