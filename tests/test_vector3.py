"""The written-out cross product against numpy's, bit for bit, and a hand-worked case."""

import numpy as np

from tactile_drake.base.vector3 import cross


def test_cross_hand_worked():
    np.testing.assert_array_equal(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(cross([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]), [-3.0, 6.0, -3.0])


def test_cross_is_numpys_bit_for_bit():
    rng = np.random.default_rng(7)
    for _ in range(200):
        a, b = rng.standard_normal(3), rng.standard_normal(3)
        np.testing.assert_array_equal(cross(a, b), np.cross(a, b))
        A, B = rng.standard_normal((5, 3)), rng.standard_normal((5, 3))
        np.testing.assert_array_equal(cross(A, B), np.cross(A, B))
        np.testing.assert_array_equal(cross(A, b), np.cross(A, b))
