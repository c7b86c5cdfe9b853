"""Torque-ratio localisation and line intersection against hand-worked and constructed cases."""

import numpy as np
import pytest

from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.contact_localization import (
    torque_increment_nm,
    fit_along_link,
    force_at_point,
    is_tip_contact,
    line_intersection,
    locate_on_link,
    perpendicular_basis,
    planar_contact_distance_m,
    side_reading_of_tip_force_m,
    stationary_distances_m,
)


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


def surface_point_from_lines(line_a, line_b, length_m):
    """Where two surface lines meet (a window of just those two, whatever their turn)."""
    if line_a is None or line_b is None:
        return None
    from tactile_drake.perception.line_contact_location import surface_point_from_window

    return surface_point_from_window([line_a, line_b], length_m, pair_turn_rad=0.0, window_turn_rad=np.pi)


def test_surface_point_from_lines_rolling_round_a_post():
    """A forearm (radius 0.03) rolling round a post of radius 0.04 centred at c: its axis lines
    are tangent to the circle of radius 0.07; two of them 1 degree apart meet near the tangent
    points, and the surface point lies on the post (0.04 from c) within 0.1 mm."""
    from tactile_drake.perception.line_contact_location import surface_line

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
    from tactile_drake.perception.line_contact_location import surface_line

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


def _forearm(model, angles):
    _, J0 = model.forearm_point_jacobian(angles, 0.0)
    _, J1 = model.forearm_point_jacobian(angles, 1.0)
    elbow, tip = model.forearm_line_m(angles)
    return J0, J1, (tip - elbow) / np.linalg.norm(tip - elbow)


def test_force_at_a_known_point_is_recovered(model):
    """A push on the tip's centre with a part along the forearm: the tip model finds it."""
    angles = np.radians([10.0, 0.0, 0.0, 60.0])
    J0, J1, axis = _forearm(model, angles)
    force = np.array([0.3, 0.0, 2.0])
    tau = (J0 + 0.241 * (J1 - J0)).T @ force
    found, residual = force_at_point(tau, J0 + 0.241 * (J1 - J0))
    np.testing.assert_allclose(found, force, atol=1e-9)
    assert residual < 1e-9


def test_side_reading_of_a_tip_force_hand_worked():
    """L = 0.241 m, theta_4 = 60 deg (tan = 1.732), F_n = 1 N: F_a = 0 reads at the tip itself;
    F_a = -0.5 N at 0.241 / (1 + 0.866) = 0.1292 m, inside; F_a = +0.5 N at 0.241 / 0.134 =
    1.798 m, past the end."""
    assert side_reading_of_tip_force_m(0.241, 1.0, 0.0, np.radians(60)) == pytest.approx(0.241)
    assert side_reading_of_tip_force_m(0.241, 1.0, -0.5, np.radians(60)) == pytest.approx(0.12915, abs=1e-4)
    assert side_reading_of_tip_force_m(0.241, 1.0, 0.5, np.radians(60)) == pytest.approx(1.7985, abs=1e-3)


@pytest.mark.parametrize("normal_n, axial_n", [(1.0, -0.5), (-1.0, -0.5)])
def test_a_tip_force_reads_where_the_formula_says_and_is_recognised_past_the_end(model, normal_n, axial_n):
    """A push on the tip, back toward the elbow (F_a < 0), at theta_4 = 60 deg. With F_n = +1 N
    the side model reads it at d' = 0.129 m, inside: it is taken for a side contact there (two
    torques cannot tell the two apart). With F_n = -1 N, d' = 1.80 m lies past the end: the side
    model stops at the end, and the tip is recognised."""
    angles = np.radians([30.0, 0.0, 0.0, 60.0])
    J0, J1, axis = _forearm(model, angles)
    force = normal_n * np.cross([0.0, 1.0, 0.0], axis) + axial_n * axis
    J_tip = J0 + 0.241 * (J1 - J0)
    tau = J_tip.T @ force
    d, _, _ = locate_on_link(tau, J0, J1, axis, 0.241)
    tip_force, _ = force_at_point(tau, J_tip)
    expected = side_reading_of_tip_force_m(0.241, normal_n, axial_n, angles[3])
    if normal_n > 0:
        assert expected == pytest.approx(0.1292, abs=1e-3)
        assert d == pytest.approx(expected, abs=2e-4)
        assert not is_tip_contact(d, tip_force, axis, 0.241)
    else:
        assert expected == pytest.approx(1.80, abs=0.01)
        assert d == pytest.approx(0.241)
        assert is_tip_contact(d, tip_force, axis, 0.241)
        np.testing.assert_allclose(tip_force, force, atol=1e-9)
    # a pull on the tip (outward along the forearm) is never a tip contact
    assert not is_tip_contact(0.241, -axial_n * axis, axis, 0.241)


def test_tip_surface_point_hand_worked():
    """A tip of radius 0.03 m centred at (0.2, 0, -0.37), pushed straight up (+z) and pressed 4 mm
    in: the undeformed surface lies 0.026 m below the centre."""
    from tactile_drake.perception.line_contact_location import tip_surface_point

    point = tip_surface_point([0.2, 0.0, -0.37], [0.0, 0.0, 2.0], radius_m=0.03, indentation_m=0.004)
    np.testing.assert_allclose(point, [0.2, 0.0, -0.396])


def test_locator_keeps_the_first_touch_and_the_release_after_sliding(model):
    """The LineContactLocator in a small diagram. The elbow turns at 0.5 rad/s from 30 deg. The
    force: 0.2 N from 0.1 s, a flicker to 0 at 0.15 s, 2 N from 0.2 s with the arm sliding from
    0.25 to 0.45 s, 0.1 N from 0.5 s with 11.5 N over its last 5 ms (as the contact estimator's
    can read while the torques fall to noise), off at 0.6 s; a later touch with sliding at
    0.8-0.9 s. The first touch is the line at 0.1 s with 0.2 N; the release is the line of the
    last tick before 0.6 s, with the first touch's force, and the later touch does not replace
    it."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    from tactile_drake.perception.line_contact_location import TOUCH_LINE
    from tactile_drake.perception.line_contact_locator import LineContactLocator

    def angles_at(t):
        return np.radians([30.0, 0.0, 0.0, 30.0]) + [0.0, 0.0, 0.0, 0.5 * t]

    def steps(times, values):
        return TrajectorySource(PiecewisePolynomial.ZeroOrderHold(times, np.array([values])))

    builder = DiagramBuilder()
    locator = builder.AddSystem(LineContactLocator(model))
    angles = PiecewisePolynomial.FirstOrderHold([0.0, 1.0], np.column_stack([angles_at(0.0), angles_at(1.0)]))
    builder.Connect(builder.AddSystem(TrajectorySource(angles)).get_output_port(), locator.GetInputPort("link_angles_rad"))
    times = [0.0, 0.1, 0.15, 0.2, 0.25, 0.45, 0.5, 0.5945, 0.6, 0.8, 0.9, 1.0, 2.0]
    force = steps(times, [0.0, 0.2, 0.0, 2.0, 2.0, 2.0, 0.1, 11.5, 0.0, 0.5, 0.0, 0.0, 0.0])
    sliding = steps(times, [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    builder.Connect(builder.AddSystem(force).get_output_port(), locator.GetInputPort("contact_force_n"))
    builder.Connect(builder.AddSystem(sliding).get_output_port(), locator.GetInputPort("contact"))
    builder.Connect(builder.AddSystem(ConstantVectorSource([0.0, 0.0, 1.0])).get_output_port(), locator.GetInputPort("push_direction"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(1.0)
    context = locator.GetMyContextFromRoot(simulator.get_context())
    first, release = locator.GetOutputPort("touch_lines").Eval(context).reshape(2, TOUCH_LINE.size)
    for row, time_s, force_n in ((first, 0.1, 0.2), (release, 0.599, 0.2)):
        assert row[TOUCH_LINE["valid"]] == 1.0
        assert row[TOUCH_LINE["time_s"]] == pytest.approx(time_s, abs=1.5e-3)
        assert row[TOUCH_LINE["force_n"]] == pytest.approx(force_n)
        elbow, tip = model.forearm_line_m(angles_at(row[TOUCH_LINE["time_s"]]))
        np.testing.assert_allclose(row[TOUCH_LINE["elbow_m"]], elbow, atol=1e-9)
        np.testing.assert_allclose(row[TOUCH_LINE["axis"]], (tip - elbow) / np.linalg.norm(tip - elbow), atol=1e-9)


def test_offset_noise_over_the_turn_between_paired_lines():
    """Why points come from the lines of a window of turn: two lines through a vertex, the second
    moved 0.5 mm along its normal (the indentation's jitter), meet 0.5 mm / sin(turn) along the
    first from the vertex: 57.3 mm for 0.5 degrees, 14.3 mm for 2."""

    for turn_deg, along_mm in ((0.5, 57.3), (2.0, 14.33)):
        point = surface_point_from_lines(_line_through(VERTEX, 0.0), _line_through(VERTEX, turn_deg, 0.0005), length_m=0.241)
        assert np.linalg.norm(point - VERTEX) * 1e3 == pytest.approx(along_mm, rel=2e-3)


VERTEX = np.array([0.25, 0.0, -0.28])


def _line_through(point, angle_deg, offset_m=0.0):
    """A line in the x-z plane at `angle_deg`, through `point` moved `offset_m` along its normal,
    starting 0.1 m before it (a surface line: origin, axis)."""
    a = np.radians(angle_deg)
    u, n = np.array([np.cos(a), 0.0, np.sin(a)]), np.array([-np.sin(a), 0.0, np.cos(a)])
    return point - 0.1 * u + offset_m * n, u


def test_meeting_point_of_lines():
    """Lines that meet give their point and no gap; three tangents of a circle of radius 0.1
    (the lines n . x = 0.1 at -4, 0 and 4 degrees) meet 0.1 (1 + <phi^2> / 2) from the centre on
    the middle one's normal, by hand 0.1 (1 + 0.0032487 / 2); parallel lines give None."""
    from tactile_drake.perception.contact_localization import meeting_point_of_lines

    lines = [_line_through(VERTEX, a) for a in (0.0, 3.0, 7.0)]
    point, gap = meeting_point_of_lines([p for p, _ in lines], [u for _, u in lines])
    np.testing.assert_allclose(point, VERTEX, atol=1e-12)
    assert gap == pytest.approx(0.0, abs=1e-12)
    origins, axes = [], []
    for phi in np.radians([-4.0, 0.0, 4.0]):
        normal, tangent = np.array([np.sin(phi), 0.0, np.cos(phi)]), np.array([np.cos(phi), 0.0, -np.sin(phi)])
        origins.append(0.1 * normal - 0.05 * tangent)
        axes.append(tangent)
    point, _ = meeting_point_of_lines(origins, axes)
    mean_square = 2 * np.radians(4.0) ** 2 / 3  # of -4, 0, 4 degrees
    # n . x = 0.1 for each: z cos(phi) = 0.1, least squares z = 0.1 sum cos / sum cos^2
    cosines = np.cos(np.radians([-4.0, 0.0, 4.0]))
    assert point[2] == pytest.approx(0.1 * cosines.sum() / (cosines**2).sum(), rel=1e-12)
    assert point[2] == pytest.approx(0.1 * (1 + mean_square / 2), rel=1e-5)
    assert point[0] == pytest.approx(0.0, abs=1e-12)
    assert meeting_point_of_lines([[0, 0, 0], [0, 0, 1]], [[1, 0, 0], [1, 0, 0]]) is None


def test_window_of_lines_over_a_vertex_averages_the_jitter():
    """Over a vertex, lines every 0.5 degrees with a 0.5 mm jitter of their offsets: the window's
    point (16 lines over 8 degrees) lies within a few millimetres of the vertex, where pairs 2
    degrees apart scatter by about 20 mm (41 sigma); lines spanning less than the pair's turn give
    no point, and lines that turn about the elbow (a press) meet at the joint: none."""
    from tactile_drake.perception.line_contact_location import surface_point_from_window

    rng = np.random.default_rng(3)
    window_errors, pair_errors = [], []
    for _ in range(200):
        lines = [_line_through(VERTEX, a, rng.normal(0.0, 0.0005)) for a in np.arange(0.0, 8.01, 0.5)]
        window_errors.append(np.linalg.norm(surface_point_from_window(lines, 0.241) - VERTEX))
        pair = surface_point_from_lines(lines[-5], lines[-1], 0.241)
        if pair is not None:
            pair_errors.append(np.linalg.norm(pair - VERTEX))
    assert np.sqrt(np.mean(np.square(window_errors))) < 0.005
    assert np.sqrt(np.mean(np.square(pair_errors))) > 3 * np.sqrt(np.mean(np.square(window_errors)))
    assert surface_point_from_window([_line_through(VERTEX, a) for a in (0.0, 1.0, 2.0, 3.0)], 0.241) is None
    elbow = np.zeros(3)
    swing = [(elbow, np.array([np.cos(a), 0.0, np.sin(a)])) for a in np.radians(np.arange(0.0, 8.01, 0.5))]
    assert surface_point_from_window(swing, 0.241) is None


@pytest.mark.parametrize("d_true", [-0.03, 0.0, 0.013, 0.05, 0.12, 0.19, 0.241, 0.27])
def test_closed_form_finds_the_dense_grid_point(model, d_true):
    """The closed form's d is the best of 200001 points over the link, to within their spacing,
    and fits at least as well; a push beyond either end is placed at that end."""
    link = np.radians([30.0, 5.0, -10.0, 60.0])
    _, J0 = model.forearm_point_jacobian(link, 0.0)
    _, J1 = model.forearm_point_jacobian(link, 1.0)
    elbow, tip = model.forearm_line_m(link)
    axis = (tip - elbow) / np.linalg.norm(tip - elbow)
    J = J0 + d_true * (J1 - J0)
    push = np.cross(axis, [0.0, 1.0, 0.0])
    tau = J.T @ (2.0 * push / np.linalg.norm(push)) + np.array([0.003, -0.002, 0.001, 0.002])
    weights = 1.0 / np.array([12.5, 10.5, 4.5, 4.5])
    d, force, residual = locate_on_link(tau, J0, J1, axis, 0.241, weights)
    B = perpendicular_basis(axis)
    A0, A1 = (J0.T @ B) * weights[:, None], ((J1 - J0).T @ B) * weights[:, None]
    grid = np.linspace(0.0, 0.241, 200001)
    fits, f0, f1 = fit_along_link(A0, A1, tau * weights, grid)
    best = int(np.argmin(fits))
    assert d == pytest.approx(grid[best], abs=0.241 / 200000)
    assert residual <= fits[best] / np.linalg.norm(tau * weights) + 1e-12
    np.testing.assert_allclose(force, B @ [f0[best], f1[best]], atol=1e-4)
    assert d == pytest.approx(min(max(d_true, 0.0), 0.241), abs=2e-3)


def test_stationary_points_of_a_hand_worked_ratio():
    """N = 1 + d^2 over D = 1: N' D - N D' = 2 d, one stationary point, at 0."""
    roots = stationary_distances_m([1.0, 0.0, 1.0], [1.0])
    np.testing.assert_allclose(roots, [0.0], atol=1e-12)
    # N = d^2, D = d^2 - 2 d + 2: N' D - N D' = 2 d (d^2 - 2 d + 2) - d^2 (2 d - 2) = -2 d^2 + 4 d,
    # roots 0 and 2.
    np.testing.assert_allclose(sorted(stationary_distances_m([0.0, 0.0, 1.0], [2.0, -2.0, 1.0])), [0.0, 2.0], atol=1e-12)


def test_torque_increments_drop_the_offsets_and_keep_the_ratios():
    """tau = g F(theta) + b with F = 3 (theta / 0.02)^2 over theta in [0, 0.02] rad (a quadratic
    law), g = (0.40, 0, 0, 0.10) m and an offset b = (-0.025, 0.01, 0, 0.003) Nm: the increments'
    ratio is g's exactly, 4.0, whatever b, where the absolute torques at the top give
    (1.2 - 0.025) / (0.3 + 0.003) = 3.878."""
    theta = np.linspace(0.0, 0.02, 201)
    force = 3.0 * (theta / 0.02) ** 2
    g = np.array([0.40, 0.0, 0.0, 0.10])
    offset = np.array([-0.025, 0.01, 0.0, 0.003])
    tau = np.outer(force, g) + offset
    increment = torque_increment_nm(tau, theta, 0.02)
    assert increment[0] / increment[3] == pytest.approx(4.0, rel=1e-12)
    assert increment[1] == pytest.approx(0.0, abs=1e-15)
    assert tau[-1, 0] / tau[-1, 3] == pytest.approx(3.878, abs=1e-3)
    # The least-squares slope of 3 (x / 0.02)^2 on x over [0, 0.02] is 3 / 0.02 (the chord's),
    # times the span 0.02: 3 N, so 1.2 Nm at the shoulder.
    assert increment[0] == pytest.approx(1.2, rel=2e-3)
    assert torque_increment_nm(tau[:2], theta[:2], 0.02) is None
    assert torque_increment_nm(tau, np.zeros_like(theta), 0.02) is None


@pytest.mark.parametrize("gap_force_n, kept", [(1.5, True), (0.0, False)])
def test_locator_keeps_its_lines_between_steady_spells_while_the_contact_lasts(model, gap_force_n, kept):
    """A soft object's force dips out of the steady band and back as the arm moves along it: the
    tracker's `following` (the locator's `contact`) drops for 50 ms at 1.5 N. The lines of the
    first spell are kept for the next (each spell alone turns the forearm less than the lines
    of one point span); where the force is gone in the gap, the contact ended: they are cleared.
    (Before, any drop of `following` cleared them: a box at 0.34 k_r was followed over 9 degrees
    with no point made.)"""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    from tactile_drake.perception.line_contact_locator import LineContactLocator

    start, end = np.radians([30.0, 0.0, 0.0, 30.0]), np.radians([30.0, 0.0, 0.0, 30.0]) + [0.0, 0.0, 0.0, 0.5]
    builder = DiagramBuilder()
    locator = builder.AddSystem(LineContactLocator(model))
    angles = PiecewisePolynomial.FirstOrderHold([0.0, 1.0], np.column_stack([start, end]))
    builder.Connect(builder.AddSystem(TrajectorySource(angles)).get_output_port(), locator.GetInputPort("link_angles_rad"))
    times = [0.0, 0.2, 0.3, 0.35, 1.0]

    def steps(values):
        return builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(times, np.array([values])))).get_output_port()

    builder.Connect(steps([0.0, 2.0, gap_force_n, 2.0, 2.0]), locator.GetInputPort("contact_force_n"))
    builder.Connect(steps([0.0, 1.0, 0.0, 1.0, 1.0]), locator.GetInputPort("contact"))
    builder.Connect(builder.AddSystem(ConstantVectorSource([0.0, 0.0, 1.0])).get_output_port(), locator.GetInputPort("push_direction"))
    simulator = Simulator(builder.Build())
    simulator.AdvanceTo(0.345)
    lines = locator.GetMyContextFromRoot(simulator.get_context()).get_abstract_state(0).get_value()["lines"]
    assert (len(lines) > 0) == kept
