"""The outline an arm traced, from its contact points (seed 000 III-C and Fig. 7): the vertex where
the forearm pivoted, the contour as linear, arc and quadratic B-spline interpolations, and each
curve's distance to a true outline (for scoring). Plain functions on the gathered points, in the
arm's x-z plane; nothing here reads the plant."""

import numpy as np

from tactile_drake.perception.contact_estimation import indentation_from_estimate_m
from tactile_drake.perception.line_contact_location import POINT, TOUCH_LINE, surface_line, unpack_points
from tactile_drake.perception.shape import (
    arc_interpolation,
    control_points,
    distance_to_polyline,
    find_vertex,
    linear_interpolation,
    meeting_of_touch_lines,
    quadratic_bspline,
    traces_arc_between,
)

# The arm's plane is y = 0: the columns (x, z) of a gathered point, and of a world vector.
IN_PLANE = [POINT["position_m"].start, POINT["position_m"].start + 2]  # x and z
XZ = [0, 2]
# Contact points are averaged into about one control point per this much of the traced outline.
CONTROL_POINT_SPACING_M = 0.01
# Points of a vertex lie within this of one another, and at least this fraction of all points.
VERTEX_RADIUS_M = 0.008
VERTEX_MIN_FRACTION = 0.2
# The first touch's and the release's lines locate the vertex where they turn by at least this
# and meet within this of the points' cluster (else the forearm did not touch first and leave
# last at the vertex it pivoted over).
TOUCH_LINES_MIN_ANGLE_RAD = np.radians(10.0)
TOUCH_LINES_AGREEMENT_M = 0.03
# The points between the touch lines trace an outline if a circle holds them and touches both
# lines within this. Measured: the logs' circles hold their points within 1.3 mm and touch the
# lines within 0.8 mm; those of the boxes of rubber sponge and stiffer (a hydroelastic vertex is
# rounded) within 1.2 and 1.9 mm; the sponge box's miss a line by 5-21 mm.
ARC_TOLERANCE_M = 0.003


def gathered_points(log: dict) -> np.ndarray:
    """The shape gatherer's points as rows (see the locator's POINT: time, x, y, z)."""
    packed = log.get("line_points")
    if packed is None:
        return np.zeros((0, POINT.size))
    return unpack_points(packed)


def _touch_rows(log: dict):
    """The shape gatherer's two TOUCH_LINE rows (first touch, release), or None without both."""
    packed = log.get("touch_lines")
    if packed is None:
        return None
    rows = np.asarray(packed, dtype=float).reshape(2, TOUCH_LINE.size)
    return rows if (rows[:, TOUCH_LINE["valid"]] > 0).all() else None


def touches(log: dict) -> list:
    """The shape gatherer's forearm lines at the first touch and at the release: two (elbow,
    unit axis, force) in the arm's (x, z) plane, or [] without both."""
    rows = _touch_rows(log)
    if rows is None:
        return []
    found = []
    for row in rows:
        axis = row[TOUCH_LINE["axis"]][XZ]
        found.append((row[TOUCH_LINE["elbow_m"]][XZ], axis / np.linalg.norm(axis), float(row[TOUCH_LINE["force_n"]])))
    return found


def touch_times_s(log: dict):
    """The times (s) of the first touch's and the release's forearm lines, or None without both."""
    rows = _touch_rows(log)
    return None if rows is None else (float(rows[0, TOUCH_LINE["time_s"]]), float(rows[1, TOUCH_LINE["time_s"]]))


def pivot_window_s(points, vertex_method: str, touch_lines: list, times_s):
    """When the forearm pivoted over a vertex rather than rolled along an outline: the touch lines
    (`estimate_vertex`'s) met at a vertex, and the points (rows of POINT) gathered between
    the two touches (`times_s`) do not trace an arc from one line to the other
    (`traces_arc_between`). The window (start, end) in s, or None."""
    if vertex_method != "touch_lines" or times_s is None or len(touch_lines) != 2:
        return None
    p = np.asarray(points, dtype=float)
    t = p[:, POINT["time_s"]]
    during = p[(t >= times_s[0]) & (t <= times_s[1])][:, IN_PLANE]
    if len(during) < 3 or traces_arc_between(during, *touch_lines, ARC_TOLERANCE_M):
        return None
    return times_s


def points_over_vertex(points, vertex, window_s) -> np.ndarray:
    """Seed III-C: "in presence of vertex the lines intersect in one point". The contact points
    (rows of POINT) gathered while the forearm pivoted over the vertex (`window_s`, from
    `pivot_window_s`) are that one point: each becomes the vertex (x, z). Where they landed
    instead is the indentation misjudged, not outline. The rest are kept."""
    p = np.array(points, dtype=float)
    t = p[:, POINT["time_s"]]
    during = (t >= window_s[0]) & (t <= window_s[1])
    p[np.ix_(during, IN_PLANE)] = vertex
    return p


def estimate_vertex(points_xz, touched: list, estimate, radius_m: float, forearm_length_m: float):
    """Seed III-C's vertex. The cluster of contact points where the forearm pivoted
    (`find_vertex`) says there is one. Each line `touched` (`touches`) is moved onto the
    undeformed surface toward the cluster (the object's side of the forearm) by the radius less
    the indentation that the estimator's contact law gives at its force; where these two lines
    meet near the cluster (`meeting_of_touch_lines`), that is the vertex, else the cluster's mean.
    Returns (vertex or None, the cluster's mean or None, "touch_lines" | "cluster" | None, the
    two surface lines or [])."""
    cluster = find_vertex(points_xz, VERTEX_RADIUS_M, VERTEX_MIN_FRACTION)
    if cluster is None:
        return None, None, None, []
    lines = [surface_line(elbow, axis, elbow - cluster, radius_m, indentation_from_estimate_m(force_n, estimate)) for elbow, axis, force_n in touched]
    lines = [line for line in lines if line is not None]
    if len(lines) == 2:
        met = meeting_of_touch_lines(*lines, forearm_length_m, TOUCH_LINES_MIN_ANGLE_RAD)
        if met is not None and np.linalg.norm(met - cluster) <= TOUCH_LINES_AGREEMENT_M:
            return met, cluster, "touch_lines", lines
    return cluster, cluster, "cluster", lines


def reconstruct_contour(points_xz) -> dict:
    """Seed 000 Fig. 7 b-d from the contact points (x, z) in the order found: control points,
    then the linear, arc and quadratic B-spline (eq. 9) interpolations."""
    p = np.asarray(points_xz, dtype=float)
    if len(p) < 3:
        return {}
    length = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1)))
    span = float(np.linalg.norm(p[-1] - p[0]))
    # Scattered points walk back and forth: space the control points along the span traced.
    count = int(np.clip(round(max(span, 1e-9) / CONTROL_POINT_SPACING_M) + 1, 3, len(p)))
    controls = control_points(p, count)
    return {
        "control": controls,
        "linear": linear_interpolation(controls),
        "arc": arc_interpolation(controls),
        "bspline": quadratic_bspline(controls),
        "path_length_m": length,
    }


def distance_to_outlines(points_xz, outlines) -> np.ndarray:
    """Each point's distance to the nearest of several true outlines (one per object)."""
    return np.min([distance_to_polyline(points_xz, outline) for outline in outlines], axis=0)


def to_3d(points_xz) -> list:
    """Points (x, z) of the arm's plane as [x, 0, z] lists, for summary.json."""
    return [[float(x), 0.0, float(z)] for x, z in points_xz]
