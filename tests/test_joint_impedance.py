"""Seed 000 eqs. (10)-(14): the closed-form discretisation against the matrix exponential."""

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.signal import cont2discrete

from tactile_drake.control.joint_impedance import (
    continuous_impedance,
    critical_damping,
    discrete_critically_damped_impedance,
    impedance_step,
)


@pytest.mark.parametrize("K, J, T", [(10.0, 0.05, 0.001), (400.0, 0.2, 0.002), (1.0, 1.0, 0.01)])
def test_closed_form_equals_expm(K, J, T):
    D = critical_damping(K, J)
    A, B = continuous_impedance(K, D, J)
    A_d, B_d = discrete_critically_damped_impedance(K, J, T)
    np.testing.assert_allclose(A_d, expm(A * T), rtol=1e-10, atol=1e-14)
    Ad_ref, Bd_ref, *_ = cont2discrete((A, B[:, None], np.eye(2), np.zeros((2, 1))), T, method="zoh")
    np.testing.assert_allclose(B_d, Bd_ref[:, 0], rtol=1e-8, atol=1e-15)


def test_hand_worked_numbers():
    # K = 4, J = 1: omega = 2, D = 4; T = 0.5: exp(-1) = 0.367879
    A_d, B_d = discrete_critically_damped_impedance(4.0, 1.0, 0.5)
    e = np.exp(-1.0)
    np.testing.assert_allclose(A_d, e * np.array([[2.0, 0.5], [-2.0, 0.0]]))
    np.testing.assert_allclose(B_d, [(1 - 2 * e) / 4, 0.5 * e])


def test_step_response_settles_at_tau_over_k_without_overshoot():
    K, J, T = 50.0, 0.1, 0.001
    A_d, B_d = discrete_critically_damped_impedance(K, J, T)
    x, history = np.zeros(2), []
    for _ in range(3000):
        x = impedance_step(x, 0.5, A_d, B_d)
        history.append(x[0])
    assert history[-1] == pytest.approx(0.5 / K, rel=1e-6)
    assert max(history) <= 0.5 / K * (1 + 1e-9)  # critically damped: no overshoot


def test_rejects_non_positive_parameters():
    with pytest.raises(ValueError):
        discrete_critically_damped_impedance(0.0, 1.0, 0.001)
