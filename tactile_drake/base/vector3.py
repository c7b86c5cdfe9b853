"""Small-vector arithmetic for the per-tick paths: numpy's general `cross` spends more than ten
times the arithmetic's cost on a 3-vector in axis handling and dispatch (measured here). The same
operation written out, bit for bit numpy's result."""

import numpy as np


def cross(a, b) -> np.ndarray:
    """a x b for 3-vectors, or row by row for two k x 3 stacks (as np.cross)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.ndim == 1 and b.ndim == 1:
        return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
    a, b = np.broadcast_arrays(a, b)
    out = np.empty(a.shape)
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out
