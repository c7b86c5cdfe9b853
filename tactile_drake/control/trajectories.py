"""Desired tip paths in time: the fifth-order time scaling and seed 002's circle, followed by a
straight move to a point and a dwell there (the seed's path never rests against its wall)."""

import dataclasses

import numpy as np


def quintic_time_scaling(t_s: float, duration_s: float):
    """s(t) = 10 u^3 - 15 u^4 + 6 u^5, u = t / T, and its first two time derivatives: 0 to 1 with
    zero velocity and acceleration at both ends (the seed's "fifth-order polynomial of time").
    Before 0 it is 0, after T it is 1. Peak s' = 15 / (8 T) at u = 1/2."""
    u = min(max(t_s / duration_s, 0.0), 1.0)
    s = u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
    if t_s <= 0.0 or t_s >= duration_s:
        return s, 0.0, 0.0
    s_dot = 30.0 * u**2 * (1.0 - u) ** 2 / duration_s
    s_ddot = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / duration_s**2
    return s, s_dot, s_ddot


@dataclasses.dataclass(frozen=True)
class CircleThenDwell:
    """One turn of a circle, from and back to its point at `start_angle_rad`, time-scaled by
    `quintic_time_scaling` over `turn_duration_s`; then a straight move (same scaling) over
    `move_duration_s` to `dwell_point_m`, held there.

    `direction` +1 turns counterclockwise seen from +z (the angle grows), -1 clockwise.
    """

    center_m: np.ndarray
    radius_m: float
    start_angle_rad: float
    direction: float
    turn_duration_s: float
    move_duration_s: float
    dwell_point_m: np.ndarray

    def start_m(self) -> np.ndarray:
        return self._on_circle(self.start_angle_rad)

    def _on_circle(self, angle):
        return np.asarray(self.center_m, dtype=float) + self.radius_m * np.array([np.cos(angle), np.sin(angle)])

    def at(self, t_s: float):
        """(x_d, x_d', x_d''), each (2,): m, m/s, m/s^2."""
        if t_s < self.turn_duration_s:
            s, s_dot, s_ddot = quintic_time_scaling(t_s, self.turn_duration_s)
            turn = 2.0 * np.pi * self.direction
            angle, rate, accel = self.start_angle_rad + turn * s, turn * s_dot, turn * s_ddot
            radial = np.array([np.cos(angle), np.sin(angle)])
            tangent = np.array([-np.sin(angle), np.cos(angle)])
            x = np.asarray(self.center_m, dtype=float) + self.radius_m * radial
            v = self.radius_m * rate * tangent
            a = self.radius_m * (accel * tangent - rate**2 * radial)
            return x, v, a
        start, end = self.start_m(), np.asarray(self.dwell_point_m, dtype=float)
        s, s_dot, s_ddot = quintic_time_scaling(t_s - self.turn_duration_s, self.move_duration_s)
        return start + s * (end - start), s_dot * (end - start), s_ddot * (end - start)
