"""Where successive forearm lines meet, as plain math (seed 000 section III-C): each line moved
onto the object's undeformed surface, the point where the lines of a window of the forearm's
turn meet best (or where two lines cross), the surface under the rounded tip, and the rows in
which the line contact locator (`line_contact_locator.py`) hands its points and touch lines on."""

import numpy as np

from tactile_drake.base.signal_layout import SignalLayout
from tactile_drake.perception.contact_localization import meeting_point_of_lines

# Each point is where the lines of the last WINDOW_TURN_RAD of the forearm's turn meet best
# (`meeting_point_of_lines`), once they span at least PAIR_TURN_RAD: the error along the line is
# the lines' offset noise over their turn (the indentation from the estimator's force jitters by
# ~0.5 mm, which between two lines 0.5 deg apart is 57 mm along the forearm, 2 deg apart 14 mm;
# 16 lines over 8 deg, 3 mm). Over a vertex every line passes through it and that error is the
# point's distance from the outline (the 45-degree faces of a box on its edge: 0.7 of it). On a
# round outline of radius R the lines' meeting lies outside it by about R Phi^2 / 24 for a
# window Phi: 0.08 mm at R = 0.1 m and 8 deg.
PAIR_TURN_RAD = np.radians(4.0)
WINDOW_TURN_RAD = np.radians(8.0)
# Intersections nearer the elbow than this are the joint itself, not a contact.
MIN_DISTANCE_FROM_JOINT_M = 0.02
# A touch line: [valid, t, elbow xyz, axis xyz, force] (1, s, m, -, N).
# A gathered point's row in the `points` output, after the leading count: time (s) and position
# (m, world frame).
POINT = SignalLayout("time_s", ("position_m", 3))
TOUCH_LINE = SignalLayout("valid", "time_s", ("elbow_m", 3), ("axis", 3), "force_n")


def unpack_points(packed) -> np.ndarray:
    """The `points` output as rows (see POINT): the first `count` of its CAPACITY slots."""
    packed = np.asarray(packed, dtype=float)
    return packed[1:].reshape(-1, POINT.size)[: int(packed[0])]


def surface_line(elbow, axis, push_direction, radius_m, indentation_m=0.0):
    """The forearm's axis line moved onto the object's undeformed surface: against the push (the
    object is on that side) by the forearm's radius less the indentation by which the surface is
    pressed in. (point, axis), or None without a push across the forearm."""
    axis = np.asarray(axis, dtype=float)
    push = np.asarray(push_direction, dtype=float)
    push = push - (push @ axis) * axis
    if np.linalg.norm(push) < 1e-9:
        return None
    return np.asarray(elbow, dtype=float) - (radius_m - indentation_m) * push / np.linalg.norm(push), axis


def tip_surface_point(tip_centre, push_direction, radius_m, indentation_m=0.0):
    """The object's undeformed surface under a rounded tip: from the tip's centre against the
    push (the object is on that side) by the tip's radius less the indentation."""
    push = np.asarray(push_direction, dtype=float)
    return np.asarray(tip_centre, dtype=float) - (radius_m - indentation_m) * push / np.linalg.norm(push)


def surface_point_from_window(lines: list, length_m, pair_turn_rad: float = PAIR_TURN_RAD, window_turn_rad: float = WINDOW_TURN_RAD, max_gap_m=0.005):
    """Seed 000 III-C, over a window: the point where the `surface_line`s (oldest first, the last
    the newest) within `window_turn_rad` of the newest one's axis meet best
    (`meeting_point_of_lines`), if they span at least `pair_turn_rad` of turn. None for lines
    that meet no better than `max_gap_m` (their root mean square distance from the point), or
    meet off the newest line's forearm (nearer the elbow than MIN_DISTANCE_FROM_JOINT_M: lines
    that turn about the elbow, a swing or a press, meet at the joint)."""
    origin, axis = lines[-1]
    window = [line for line in lines if turn_rad(line[1], axis) <= window_turn_rad]
    if max(turn_rad(line[1], axis) for line in window) < pair_turn_rad:
        return None
    met = meeting_point_of_lines([line[0] for line in window], [line[1] for line in window])
    if met is None or met[1] > max_gap_m:
        return None
    point, _ = met
    if not MIN_DISTANCE_FROM_JOINT_M <= (point - origin) @ axis <= length_m:
        return None
    return point


def turn_rad(axis_a, axis_b) -> float:
    """The angle between two unit axes."""
    return float(np.arccos(np.clip(axis_a @ axis_b, -1.0, 1.0)))
