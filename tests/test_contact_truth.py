"""The truth's aggregation of the plant's contacts, against hand-worked numbers (the system
itself runs in every task's diagram; its scores are checked there)."""

import numpy as np
import pytest

from tactile_drake.world.truth import TRUTH, centre_of_pressure, truth_vector


def test_no_contact_is_zeros_on_no_body():
    out = truth_vector([], [], [], [])
    assert out[TRUTH["body_index"]] == -1
    assert not np.delete(out, TRUTH["body_index"]).any()


def test_two_equal_forces_act_between_them():
    """2 N up at x = 0 and at x = 1 m: 4 N up through x = 0.5 m, the normal +z, two contacts."""
    out = truth_vector([[0.0, 0.0, 2.0], [0.0, 0.0, 2.0]], [[0.0] * 3] * 2, [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [7, 9])
    np.testing.assert_allclose(out[TRUTH["force_W"]], [0.0, 0.0, 4.0])
    assert out[TRUTH["force_n"]] == pytest.approx(4.0)
    np.testing.assert_allclose(out[TRUTH["centre_of_pressure_W"]], [0.5, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(out[TRUTH["normal_W"]], [0.0, 0.0, 1.0])
    assert out[TRUTH["contact_count"]] == 2 and out[TRUTH["body_index"]] == 7  # a tie: the first


def test_the_larger_force_names_the_body_and_pulls_the_centre():
    """1 N at x = 0 on body 7, 3 N at x = 1 m on body 9: the resultant's line is where
    1 x 0 + 3 x 1 = 4 x, x = 0.75 m; body 9 carries the larger."""
    out = truth_vector([[0.0, 0.0, 1.0], [0.0, 0.0, 3.0]], [[0.0] * 3] * 2, [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], [7, 9])
    np.testing.assert_allclose(out[TRUTH["centre_of_pressure_W"]], [0.75, 0.0, 0.0], atol=1e-15)
    assert out[TRUTH["body_index"]] == 9


def test_a_moment_moves_the_line_of_action():
    """2 N up at the origin with a moment of 1 N m about +y (a hydroelastic patch's own): the
    single force that gives both acts at c with c x F = M, c = F x M / |F|^2 = (-0.5, 0, 0) m
    (check: (-0.5, 0, 0) x (0, 0, 2) = (0, 1, 0))."""
    c = centre_of_pressure([[0.0, 0.0, 2.0]], [[0.0, 1.0, 0.0]], [[0.0, 0.0, 0.0]], [1.0])
    np.testing.assert_allclose(c, [-0.5, 0.0, 0.0], atol=1e-15)
    assert np.cross(c, [0.0, 0.0, 2.0]) == pytest.approx([0.0, 1.0, 0.0])
