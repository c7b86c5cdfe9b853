"""Shape from contact points (seed 000 section III-C): linear, arc and quadratic B-spline
interpolation (eq. 9) and vertex detection. Plain numpy; the system that gathers the points comes
with the contour-following task."""

import numpy as np

from tactile_drake.perception.contact_localization import line_intersection

# Seed 000 eq. (9): S_i(t) = [t^2 t 1] (1/2) M [p_{i-1}; p_i; p_{i+1}], t in [0, 1] - the uniform
# quadratic B-spline, running from the midpoint of p_{i-1} p_i to the midpoint of p_i p_{i+1}.
BSPLINE_MATRIX = 0.5 * np.array([[1.0, -2.0, 1.0], [-2.0, 2.0, 0.0], [1.0, 1.0, 0.0]])


def quadratic_bspline(control_points, samples_per_segment: int = 10) -> np.ndarray:
    """Eq. (9) over every triple of successive control points: the curve's points in order."""
    p = np.asarray(control_points, dtype=float)
    if len(p) < 3:
        return p.copy()
    t = np.linspace(0.0, 1.0, samples_per_segment, endpoint=False)
    basis = np.column_stack([t**2, t, np.ones_like(t)]) @ BSPLINE_MATRIX  # samples x 3
    segments = [basis @ p[i - 1 : i + 2] for i in range(1, len(p) - 1)]
    last = (BSPLINE_MATRIX.sum(axis=0) @ p[-3:])[None]  # t = 1 of the last segment
    return np.vstack(segments + [last])


def linear_interpolation(points, samples_per_segment: int = 10) -> np.ndarray:
    """The polyline through the points (seed Fig. 7 b)."""
    p = np.asarray(points, dtype=float)
    t = np.linspace(0.0, 1.0, samples_per_segment, endpoint=False)[:, None]
    return np.vstack([p[i] + t * (p[i + 1] - p[i]) for i in range(len(p) - 1)] + [p[-1:]])


def fit_circle(points_2d):
    """The least-squares circle (algebraic fit) through 2-D points: (centre, radius)."""
    p = np.asarray(points_2d, dtype=float)
    A = np.column_stack([2 * p, np.ones(len(p))])
    b = (p**2).sum(axis=1)
    (cx, cy, c), *_ = np.linalg.lstsq(A, b, rcond=None)
    return np.array([cx, cy]), float(np.sqrt(c + cx**2 + cy**2))


def arc_interpolation(points_2d, samples: int = 50) -> np.ndarray:
    """The arc of the fitted circle from the first point to the last, through the middle ones
    (seed Fig. 7 c)."""
    p = np.asarray(points_2d, dtype=float)
    centre, radius = fit_circle(p)
    angles = np.unwrap(np.arctan2(p[:, 1] - centre[1], p[:, 0] - centre[0]))
    a = np.linspace(angles[0], angles[-1], samples)
    return centre + radius * np.column_stack([np.cos(a), np.sin(a)])


def detect_vertices(points, jump_m: float) -> list:
    """Indices where successive contact points jump by more than `jump_m`: in the presence of a
    vertex the forearm lines meet in one point, then the intersection moves drastically to the
    next face (seed III-C)."""
    p = np.asarray(points, dtype=float)
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    return [int(i) + 1 for i in np.flatnonzero(steps > jump_m)]


def distance_to_polyline(points, polyline) -> np.ndarray:
    """Each point's distance to a polyline (the true outline, finely sampled)."""
    p = np.asarray(points, dtype=float)
    q = np.asarray(polyline, dtype=float)
    a, b = q[:-1], q[1:]
    ab = b - a
    t = np.clip(np.einsum("pkd,kd->pk", p[:, None] - a[None], ab) / np.maximum((ab**2).sum(axis=1), 1e-300), 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return np.linalg.norm(p[:, None] - closest, axis=2).min(axis=1)


def control_points(points, count: int) -> np.ndarray:
    """`count` control points for eq. (9) from many noisy contact points in the order found:
    the means of `count` consecutive groups of equal size."""
    p = np.asarray(points, dtype=float)
    count = max(1, min(count, len(p)))
    return np.array([group.mean(axis=0) for group in np.array_split(p, count)])


def find_vertex(points, radius_m: float, min_fraction: float = 0.3):
    """Seed III-C: where the forearm pivots on a vertex, successive lines meet in one point, so
    many successive contact points coincide. The vertex is the mean of the largest group of points
    within `radius_m` of one of them, if it holds at least `min_fraction` of all; else None."""
    p = np.asarray(points, dtype=float)
    if len(p) == 0:
        return None
    near = np.linalg.norm(p[:, None] - p[None], axis=2) <= radius_m
    best = int(np.argmax(near.sum(axis=1)))
    if near[best].sum() < min_fraction * len(p):
        return None
    return p[near[best]].mean(axis=0)


def meeting_of_touch_lines(line_a, line_b, length_m: float, min_angle_rad: float):
    """Where the forearm's surface lines at its first touch and at its release meet: the vertex
    it pivoted over. At both moments the object is pressed in by the contact flag's small force
    only, so each line, moved onto the undeformed surface (`surface_line`, by the contact law's
    small indentation at that force), touches the vertex; deep in a soft object, the lines while
    sliding lie below it by the indentation, which the law knows less well. Lines are (point at
    the elbow's foot, unit axis) in the arm's (x, z) plane. None where they turn by less than
    `min_angle_rad` (ill-conditioned) or meet off either line's length."""
    (p_a, u_a), (p_b, u_b) = [(np.asarray(p, dtype=float), np.asarray(u, dtype=float)) for p, u in (line_a, line_b)]
    cross = u_a[0] * u_b[1] - u_a[1] * u_b[0]
    if abs(np.arcsin(np.clip(cross, -1.0, 1.0))) < min_angle_rad or u_a @ u_b <= 0.0:
        return None
    met, _ = line_intersection(p_a, u_a, p_b, u_b)  # in the plane the lines meet: no gap
    if not (0.0 <= (met - p_a) @ u_a <= length_m and 0.0 <= (met - p_b) @ u_b <= length_m):
        return None
    return met


def traces_arc_between(points, line_a, line_b, tolerance_m: float) -> bool:
    """Whether points (x, z) trace a smooth outline from one touch line to the other: the circle
    fitted to them (`fit_circle`) holds them within `tolerance_m` (rms) and is tangent to both
    lines (point, unit axis) within it, as an outline must be where the forearm lay along it at
    its first touch and at its release. Over a vertex the points do not: they are where the
    intersections of lines through one point land when the indentation is misjudged, inside the
    object and drifting along the forearm as it turns (a hydroelastic vertex is rounded, so on a
    stiff object they trace a small arc, which is tangent to both)."""
    p = np.asarray(points, dtype=float)
    if len(p) < 3:
        return False
    centre, radius = fit_circle(p)
    if np.sqrt(np.mean((np.linalg.norm(p - centre, axis=1) - radius) ** 2)) > tolerance_m:
        return False
    for origin, axis in (line_a, line_b):
        offset = centre - np.asarray(origin, dtype=float)
        u = np.asarray(axis, dtype=float)
        if abs(abs(u[0] * offset[1] - u[1] * offset[0]) - radius) > tolerance_m:
            return False
    return True
