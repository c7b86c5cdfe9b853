"""Shape interpolation (seed 000 eq. 9), circle fit and vertex detection against constructed data."""

import numpy as np
import pytest

from tactile_drake.perception.shape import (
    arc_interpolation,
    detect_vertices,
    distance_to_polyline,
    fit_circle,
    linear_interpolation,
    quadratic_bspline,
)


def test_eq_9_runs_between_midpoints():
    p = np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 0.0]])
    curve = quadratic_bspline(p, samples_per_segment=2)
    np.testing.assert_allclose(curve[0], [0.5, 1.0])  # t = 0: (p0 + p1) / 2
    np.testing.assert_allclose(curve[1], [1.0, 1.5])  # t = 1/2: p0/8 + 3 p1/4 + p2/8
    np.testing.assert_allclose(curve[-1], [1.5, 1.0])  # t = 1: (p1 + p2) / 2


def test_bspline_of_points_on_a_circle_stays_near_it():
    a = np.radians(np.arange(0, 91, 10))
    p = 0.1 * np.column_stack([np.cos(a), np.sin(a)])
    curve = quadratic_bspline(p)
    radius = np.linalg.norm(curve, axis=1)
    # the control polygon's inside bias: below r (1 - cos(10 deg)) / 2 = 0.76 mm
    assert np.all(np.abs(radius - 0.1) < 0.0008)


def test_circle_fit_and_arc():
    a = np.radians(np.linspace(10, 80, 8))
    p = np.array([0.3, -0.2]) + 0.05 * np.column_stack([np.cos(a), np.sin(a)])
    centre, radius = fit_circle(p)
    np.testing.assert_allclose(centre, [0.3, -0.2], atol=1e-12)
    assert radius == pytest.approx(0.05)
    arc = arc_interpolation(p, samples=20)
    np.testing.assert_allclose(np.linalg.norm(arc - centre, axis=1), 0.05)
    np.testing.assert_allclose(arc[[0, -1]], p[[0, -1]], atol=1e-12)


def test_linear_interpolation_passes_through_points():
    p = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    line = linear_interpolation(p, samples_per_segment=4)
    assert len(line) == 9
    np.testing.assert_allclose(line[[0, 4, 8]], p)


def test_vertex_detection_and_distance():
    face_1 = np.column_stack([np.linspace(0, 0.1, 6), np.zeros(6)])
    face_2 = np.column_stack([np.full(5, 0.1), np.linspace(0.03, 0.1, 5)])
    points = np.vstack([face_1, face_2])
    assert detect_vertices(points, jump_m=0.025) == [6]
    outline = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.1]])
    np.testing.assert_allclose(distance_to_polyline(points, outline), 0.0, atol=1e-12)
    assert distance_to_polyline([[0.05, 0.01]], outline)[0] == pytest.approx(0.01)


def test_control_points_average_groups_in_order():
    from tactile_drake.perception.shape import control_points

    points = np.array([[0.0, 0.0], [0.0, 2.0], [1.0, 0.0], [1.0, 2.0], [2.0, 0.0], [2.0, 2.0]])
    np.testing.assert_allclose(control_points(points, 3), [[0, 1], [1, 1], [2, 1]])
    assert len(control_points(points, 10)) == 6


def test_find_vertex_in_a_cluster_of_points():
    """Lines pivoting on a vertex at (0.3, -0.2) meet there (within 1 mm); a few points on the
    faces either side are spread out: the vertex is the cluster's mean."""
    from tactile_drake.perception.shape import find_vertex

    rng = np.random.default_rng(0)
    cluster = np.array([0.3, -0.2]) + 0.001 * rng.standard_normal((20, 2))
    faces = np.column_stack([np.linspace(0.2, 0.28, 8), np.full(8, -0.25)])
    vertex = find_vertex(np.vstack([faces, cluster]), radius_m=0.005)
    assert np.linalg.norm(vertex - [0.3, -0.2]) < 0.001
    assert find_vertex(faces, radius_m=0.005) is None  # no cluster: no vertex


def test_distance_to_several_outlines_is_to_the_nearest():
    """Two unit squares side by side, 3 apart: a point 0.1 outside the second's left side is
    0.1 from the outlines, though 1.9 from the first's."""
    from tactile_drake.perception.contour import distance_to_outlines

    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0]])
    points = [[2.9, 0.5], [0.5, 0.5]]
    np.testing.assert_allclose(distance_to_outlines(points, [square, square + [3.0, 0.0]]), [0.1, 0.5])


def test_touch_lines_meet_at_the_vertex():
    """Two lines through (0.3, -0.2) at -15 and +15 degrees, each given by the point 0.2 m back
    along it: they meet there, 0.2 m along both. Turned by 5 degrees only, or meeting beyond a
    0.1 m forearm, they give nothing."""
    from tactile_drake.perception.shape import meeting_of_touch_lines

    vertex = np.array([0.3, -0.2])

    def line(angle_deg):
        u = np.array([np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))])
        return vertex - 0.2 * u, u

    np.testing.assert_allclose(meeting_of_touch_lines(line(-15), line(15), 0.5, np.radians(10)), vertex, atol=1e-12)
    assert meeting_of_touch_lines(line(-2.5), line(2.5), 0.5, np.radians(10)) is None
    assert meeting_of_touch_lines(line(-15), line(15), 0.1, np.radians(10)) is None


def test_vertex_from_touch_lines_not_the_sunken_cluster():
    """A vertex at (0.3, -0.2) in an object whose law is F = 5000 delta^2 (delta(0.2 N) =
    sqrt(0.2 / 5000) = 6.32 mm). The forearm (radius 30 mm) touched it first at -15 degrees and
    left it at +15 degrees, each time at 0.2 N, its axis 30 - 6.32 = 23.68 mm above the vertex;
    while sliding, the points sank 10 mm below it (an indentation misjudged). The vertex is the
    touch lines' meeting, not the cluster; without touch lines, it is the cluster."""
    from tactile_drake.perception.contact_estimator import ESTIMATE
    from tactile_drake.perception.contour import estimate_vertex

    vertex, radius = np.array([0.3, -0.2]), 0.03
    estimate = np.zeros(ESTIMATE.size)
    estimate[ESTIMATE["contact_law_coefficient"]], estimate[ESTIMATE["contact_law_exponent"]] = 5000.0, 2.0
    depth = np.sqrt(0.2 / 5000.0)
    assert depth == pytest.approx(0.00632, abs=1e-5)

    def touch(angle_deg):
        u = np.array([np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))])
        up = np.array([-u[1], u[0]])  # away from the object, which lies below
        return vertex - 0.2 * u + (radius - depth) * up, u, 0.2

    rng = np.random.default_rng(1)
    sunken = vertex + [0.0, -0.01] + 0.001 * rng.standard_normal((30, 2))
    found, cluster, method, lines = estimate_vertex(sunken, [touch(-15), touch(15)], estimate, radius, 0.3)
    assert method == "touch_lines" and len(lines) == 2
    np.testing.assert_allclose(found, vertex, atol=1e-9)
    assert np.linalg.norm(cluster - (vertex + [0.0, -0.01])) < 0.001
    found, _, method, _ = estimate_vertex(sunken, [], estimate, radius, 0.3)
    assert method == "cluster" and np.linalg.norm(found - (vertex + [0.0, -0.01])) < 0.001


def test_an_arc_between_the_touch_lines_or_a_pivot():
    """Lines at -15 and +15 degrees tangent to a circle of radius 0.09 centred at (0.3, -0.39):
    points on the circle between the tangent points trace an arc from one line to the other.
    Moved 1 mm in, they still do (within 3 mm); the same points 10 mm inside the circle do not
    touch the lines, and points strewn along a line below the lines' meeting (a pivot's, when
    the indentation is misjudged) do not lie on a circle."""
    from tactile_drake.perception.shape import traces_arc_between

    centre, radius = np.array([0.3, -0.39]), 0.09

    def tangent(angle_deg):
        a = np.radians(angle_deg)
        u, normal = np.array([np.cos(a), np.sin(a)]), np.array([-np.sin(a), np.cos(a)])
        return centre + radius * normal - 0.2 * u, u

    lines = tangent(-15.0), tangent(15.0)
    a = np.radians(np.linspace(75.0, 105.0, 20))
    arc = centre + radius * np.column_stack([np.cos(a), np.sin(a)])
    assert traces_arc_between(arc, *lines, 0.003)
    assert traces_arc_between(centre + (radius - 0.001) * np.column_stack([np.cos(a), np.sin(a)]), *lines, 0.003)
    assert not traces_arc_between(centre + (radius - 0.01) * np.column_stack([np.cos(a), np.sin(a)]), *lines, 0.003)
    rng = np.random.default_rng(0)
    strewn = np.column_stack([0.3 + rng.uniform(-0.04, 0.04, 30), np.full(30, -0.31) + rng.normal(0.0, 0.004, 30)])
    assert not traces_arc_between(strewn, *lines, 0.003)


def test_points_of_a_pivot_are_the_vertex():
    """Seed III-C: over a vertex the lines meet in one point. Points [t, x, y, z] at t = 1..5 s
    strewn in a line below the touch lines' meeting (0.3, -0.3), which turn by 30 degrees at
    2 and 4 s: the points at 2, 3 and 4 s do not trace an arc between the lines, so the window
    is (2, 4) and they become the vertex (y kept); those at 1 and 5 s stay. Points on an arc
    tangent to both lines are no pivot; nor is a vertex from the cluster. The touch times come
    from the log's touch lines."""
    from tactile_drake.perception.contour import pivot_window_s, points_over_vertex, touch_times_s
    from tactile_drake.perception.line_contact_location import TOUCH_LINE

    vertex = np.array([0.3, -0.3])
    lines = [(vertex - 0.2 * u, u) for u in (np.array([np.cos(a), np.sin(a)]) for a in np.radians([-15.0, 15.0]))]
    points = np.column_stack([np.arange(1.0, 6.0), [0.36, 0.33, 0.31, 0.28, 0.25], np.full(5, 0.001), [-0.33, -0.315, -0.314, -0.316, -0.33]])
    window = pivot_window_s(points, "touch_lines", lines, (2.0, 4.0))
    assert window == (2.0, 4.0)
    assert pivot_window_s(points, "cluster", lines, (2.0, 4.0)) is None
    moved = points_over_vertex(points, vertex, window)
    np.testing.assert_allclose(moved[1:4, [1, 3]], [vertex] * 3)
    np.testing.assert_allclose(moved[[0, 4]], points[[0, 4]])
    np.testing.assert_allclose(moved[:, [0, 2]], points[:, [0, 2]])
    # the vertex rounded to a circle of radius 0.01 tangent to both lines: an arc, no pivot
    centre = vertex - [0.0, 0.01 / np.cos(np.radians(15.0))]
    a = np.radians([80.0, 90.0, 100.0])
    rounded = np.column_stack([[2.0, 3.0, 4.0], centre[0] + 0.01 * np.cos(a), np.zeros(3), centre[1] + 0.01 * np.sin(a)])
    assert pivot_window_s(rounded, "touch_lines", lines, (2.0, 4.0)) is None

    rows = np.zeros((2, TOUCH_LINE.size))
    rows[:, TOUCH_LINE["time_s"]] = [7.3, 20.6]
    assert touch_times_s({"touch_lines": rows.ravel()}) is None  # neither line valid yet
    rows[:, TOUCH_LINE["valid"]] = 1.0
    assert touch_times_s({"touch_lines": rows.ravel()}) == (7.3, 20.6)
