"""The first-order low-pass filter (a lag), as plain functions: one sample of it, y + a (u - y),
and its gain a from the sample period and the time constant, discretised exactly (the
observers' filters) or by forward Euler (the contour tracker's lags)."""

import numpy as np


def low_pass_step(previous, new, gain):
    """One sample of a first-order low-pass: `gain` of the way from `previous` toward `new`."""
    return previous + gain * (new - previous)


def low_pass_gain(period_s: float, time_constant_s: float) -> float:
    """The gain of `low_pass_step` that discretises a first-order lag exactly, 1 - exp(-T / tau);
    1 (no lag) for a time constant of 0."""
    if time_constant_s <= 0:
        return 1.0
    return 1.0 - np.exp(-period_s / time_constant_s)


def euler_low_pass_gain(period_s: float, time_constant_s: float) -> float:
    """The gain of `low_pass_step` by forward Euler: the period over the time constant, at most 1;
    1 (no lag) for a time constant of 0."""
    return min(1.0, period_s / time_constant_s) if time_constant_s > 0 else 1.0
