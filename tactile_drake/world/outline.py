"""True outlines of the scenario's objects in the arm's plane (y = 0), for scoring only."""

import numpy as np

from tactile_drake.world.objects import PlacedObject


def _in_plane(obj: PlacedObject, points_O) -> np.ndarray:
    """Object-frame points to (x, z) in the world."""
    points_W = obj.X_WO.multiply(np.asarray(points_O, dtype=float).T).T
    return points_W[:, [0, 2]]


def true_outline_xz(obj: PlacedObject, samples: int = 720) -> np.ndarray:
    """The closed outline where the arm's plane y = 0 cuts the object, as (x, z) points: a
    circle for a cylinder lying across the plane (its axis along y), a polygon for a box whose
    faces are perpendicular to the plane. Raises ValueError for other poses."""
    spec = obj.spec
    R = obj.X_WO.rotation().matrix()
    if spec.shape == "cylinder":
        if abs(abs(R[1, 2]) - 1.0) > 1e-6:
            raise ValueError(f"{spec.name}: a cylinder's axis must lie along y to cut the plane in a circle")
        a = np.linspace(0.0, 2.0 * np.pi, samples)
        radius = spec.size_m[0]
        centre = obj.X_WO.translation()[[0, 2]]
        return centre + radius * np.column_stack([np.cos(a), np.sin(a)])
    if spec.shape in ("box", "table"):
        if abs(abs(R[1, 1]) - 1.0) > 1e-6:
            raise ValueError(f"{spec.name}: a box must have a face parallel to the plane (rotate about y only)")
        hx, _, hz = np.asarray(spec.size_m) / 2.0
        corners = np.array([[-hx, 0, -hz], [hx, 0, -hz], [hx, 0, hz], [-hx, 0, hz], [-hx, 0, -hz]])
        polygon = _in_plane(obj, corners)
        t = np.linspace(0.0, 1.0, samples // 4, endpoint=False)[:, None]
        return np.vstack([a + t * (b - a) for a, b in zip(polygon[:-1], polygon[1:])] + [polygon[-1:]])
    raise ValueError(f"{spec.name}: no outline for a {spec.shape}")


def true_outlines_xz(objects) -> list:
    """The outlines in the plane (see true_outline_xz) of the objects that have one, in the
    scenario's order; an object the plane does not cut in a circle or a polygon (a sphere, a
    tilted box) is left out, so that a run with one still gets its summary."""
    outlines = []
    for obj in objects:
        try:
            outlines.append(true_outline_xz(obj))
        except ValueError:
            continue
    return outlines


def true_vertices_xz(obj: PlacedObject) -> np.ndarray:
    """A box's four corners in the plane, (x, z)."""
    hx, _, hz = np.asarray(obj.spec.size_m) / 2.0
    return _in_plane(obj, [[-hx, 0, -hz], [hx, 0, -hz], [hx, 0, hz], [-hx, 0, hz]])
