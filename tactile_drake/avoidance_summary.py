"""The summary of a `tactile_avoidance` run: the estimates against the truth (scoring only)."""

import numpy as np

from tactile_drake.arm_model import ArmModel
from tactile_drake.materials import danger_class
from tactile_drake.outline import true_outlines_xz, true_vertices_xz
from tactile_drake.scenario import Scenario
from tactile_drake.shape import (
    arc_interpolation,
    control_points,
    distance_to_polyline,
    find_vertex,
    linear_interpolation,
    meeting_of_touch_lines,
    quadratic_bspline,
    traces_arc_between,
)
from tactile_drake.systems.contact_estimator import ESTIMATE, indentation_from_estimate_m
from tactile_drake.systems.contour_tracker import BLOCKED, FAULT, FOLLOW, REACHED, STAGE_NAMES
from tactile_drake.systems.line_contact_locator import TOUCH_LINE, TOUCH_LINE_SIZE, surface_line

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
    """The shape gatherer's points as rows [t, x, y, z]."""
    packed = log.get("line_points")
    if packed is None:
        return np.zeros((0, 4))
    return packed[1:].reshape(-1, 4)[: int(packed[0])]


def _touch_rows(log: dict):
    """The shape gatherer's two TOUCH_LINE rows (first touch, release), or None without both."""
    packed = log.get("touch_lines")
    if packed is None:
        return None
    rows = np.asarray(packed, dtype=float).reshape(2, TOUCH_LINE_SIZE)
    return rows if (rows[:, TOUCH_LINE["valid"]] > 0).all() else None


def touches(log: dict) -> list:
    """The shape gatherer's forearm lines at the first touch and at the release: two (elbow,
    unit axis, force) in the arm's (x, z) plane, or [] without both."""
    rows = _touch_rows(log)
    if rows is None:
        return []
    found = []
    for row in rows:
        axis = row[TOUCH_LINE["axis"]][[0, 2]]
        found.append((row[TOUCH_LINE["elbow_m"]][[0, 2]], axis / np.linalg.norm(axis), float(row[TOUCH_LINE["force_n"]])))
    return found


def touch_times_s(log: dict):
    """The times (s) of the first touch's and the release's forearm lines, or None without both."""
    rows = _touch_rows(log)
    return None if rows is None else (float(rows[0, TOUCH_LINE["time_s"]]), float(rows[1, TOUCH_LINE["time_s"]]))


def pivot_window_s(points, vertex_method: str, touch_lines: list, times_s):
    """When the forearm pivoted over a vertex rather than rolled along an outline: the touch lines
    (`estimate_vertex`'s) met at a vertex, and the points (rows [t, x, y, z]) gathered between
    the two touches (`times_s`) do not trace an arc from one line to the other
    (`traces_arc_between`). The window (start, end) in s, or None."""
    if vertex_method != "touch_lines" or times_s is None or len(touch_lines) != 2:
        return None
    p = np.asarray(points, dtype=float)
    during = p[(p[:, 0] >= times_s[0]) & (p[:, 0] <= times_s[1])][:, [1, 3]]
    if len(during) < 3 or traces_arc_between(during, *touch_lines, ARC_TOLERANCE_M):
        return None
    return times_s


def points_over_vertex(points, vertex, window_s) -> np.ndarray:
    """Seed III-C: "in presence of vertex the lines intersect in one point". The contact points
    (rows [t, x, y, z]) gathered while the forearm pivoted over the vertex (`window_s`, from
    `pivot_window_s`) are that one point: each becomes the vertex (x, z). Where they landed
    instead is the indentation misjudged, not outline. The rest are kept."""
    p = np.array(points, dtype=float)
    during = (p[:, 0] >= window_s[0]) & (p[:, 0] <= window_s[1])
    p[np.ix_(during, [1, 3])] = vertex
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


def _to_3d(points_xz) -> list:
    return [[float(x), 0.0, float(z)] for x, z in points_xz]


def avoidance_summary(scenario: Scenario, station, log: dict, status: str, rtf: float) -> dict:
    """The DESIGN.md keys of an avoidance run, and the figures behind them."""
    from tactile_drake.runner import _common_contact_summary, true_stiffness_at, true_surface_contact_point

    summary = _common_contact_summary(scenario, station, log, status, rtf)
    t = log["time_s"]
    stage = log["stage"][:, 0].astype(int)
    truth = log["contact_truth"]
    force = truth[:, 3]
    if (stage == FAULT).any():
        summary["status"] = "fault_stop" if status == "ok" else status
    estimate = log["estimate"][-1]
    if estimate[ESTIMATE["done"]]:
        done = int(np.argmax(log["estimate"][:, ESTIMATE["done"]] > 0))
        touching = np.flatnonzero(force[: done + 1] > 0)
        k_true = true_stiffness_at(station, log, int(touching[-1]), along_force=True) if len(touching) else None
        k_o = float(estimate[ESTIMATE["object_stiffness_n_per_m"]])
        summary.update(
            stiffness_estimate_n_per_m=k_o,
            stiffness_true_n_per_m=k_true,
            classification="dangerous" if estimate[ESTIMATE["dangerous"]] else "safe",
            classification_true=danger_class(k_true) if k_true is not None else None,
            stiffness_estimate_time_s=float(t[done]),
        )

    # Contact points from successive forearm lines, and the truth at their times.
    points = gathered_points(log)
    true_points = []
    for time_s, *_ in points:
        i = min(int(np.searchsorted(t, time_s)), len(t) - 1)
        if truth[i, 3] > 0:
            true_points.append(true_surface_contact_point(station, log["plant_state"][i], truth[i, 4:7], truth[i, :3]).tolist())
    summary["contact_points_estimated_m"] = points[:, 1:].tolist()
    summary["contact_points_true_m"] = true_points

    # The vertex, if the forearm pivoted over one (from what the arm measured, on any object), and
    # the contour of the traced outline, the points of such a pivot being that vertex.
    params = station.arm.params
    vertex, cluster, method, touch_lines = estimate_vertex(points[:, [1, 3]], touches(log), estimate, params.forearm_radius_m, params.forearm_length_m) if len(points) else (None, None, None, [])
    pivot_s = pivot_window_s(points, method, touch_lines, touch_times_s(log))
    traced = points_over_vertex(points, vertex, pivot_s) if pivot_s else points
    summary["contour_pivot_time_s"] = list(pivot_s) if pivot_s else None
    summary["contour_pivot_point_m"] = _to_3d([vertex])[0] if pivot_s else None
    outlines = true_outlines_xz(station.objects)
    contour = reconstruct_contour(traced[:, [1, 3]]) if len(traced) else {}
    if contour and outlines:
        errors = distance_to_outlines(contour["bspline"], outlines)
        summary.update(
            contour_estimated_m=_to_3d(contour["bspline"]),
            contour_error_max_m=float(errors.max()),
            contour_error_rms_m=float(np.sqrt(np.mean(errors**2))),
            contour_points_error_rms_m=float(np.sqrt(np.mean(distance_to_outlines(points[:, [1, 3]], outlines) ** 2))),
            contour_traced_span_m=float(np.linalg.norm(contour["control"][-1] - contour["control"][0])),
        )
    boxes = [obj for obj in station.objects if obj.spec.shape == "box"]  # a table top has no vertex in reach
    if boxes and len(points):
        corners = np.vstack([true_vertices_xz(obj) for obj in boxes])
        summary["vertex_estimated_m"] = None if vertex is None else _to_3d([vertex])[0]
        summary["vertex_cluster_m"] = None if cluster is None else _to_3d([cluster])[0]
        summary["vertex_method"] = method
        summary["touch_lines_m"] = [[_to_3d([p])[0], _to_3d([u])[0]] for p, u in touch_lines]
        if vertex is not None:
            nearest = corners[int(np.argmin(np.linalg.norm(corners - vertex, axis=1)))]
            summary["vertex_true_m"] = _to_3d([nearest])[0]
            summary["vertex_error_m"] = float(np.linalg.norm(nearest - vertex))

    # The target, and how near the tip came to it (truth: the plant's link angles).
    model = ArmModel(station.arm.name)
    from tactile_drake.avoidance_diagram import target_angles_rad

    target = target_angles_rad(station.arm, scenario.avoidance)
    target_tip = model.forearm_line_m(target)[1]
    final_tip = model.forearm_line_m(log["plant_state"][-1][station.arm.link_q])[1]
    error = float(np.linalg.norm(final_tip - target_tip))
    following = (stage == FOLLOW) & (force > 0)
    summary.update(
        target_reached=bool(error <= scenario.avoidance.target_tolerance_m),
        target_blocked_by="upper_arm" if (stage == BLOCKED).any() else None,
        final_position_error_m=error,
        target_tip_m=target_tip.tolist(),
        contact_force_setpoint_n=scenario.avoidance.force_setpoint_n,
        mean_contact_force_n=float(force[following].mean()) if following.any() else None,
        following_time_s=float(following.sum() * (t[1] - t[0])) if len(t) > 1 else 0.0,
        stages_reached=[STAGE_NAMES[s] for s in sorted(set(stage.tolist()))],
        reached_time_s=float(t[np.argmax(stage == REACHED)]) if (stage == REACHED).any() else None,
    )
    return summary
