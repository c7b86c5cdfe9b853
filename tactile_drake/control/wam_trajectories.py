"""The seed 001 experiments' tip targets, each a function of time to (X_o, Xd_o, Xdd_o) in
metres, m/s, m/s^2 (world frame, shoulder at the origin)."""

import dataclasses

import numpy as np

from tactile_drake.control.trajectories import quintic_time_scaling


def rest_then_cycles(time_s: float, rest_s: float, cycle_s: float):
    """Where a target that rests at its start for `rest_s`, then repeats a cycle of `cycle_s`,
    is at `time_s`: None while it rests, then (the cycle's index, the time into it)."""
    if time_s < rest_s:
        return None
    return divmod(time_s - rest_s, cycle_s)


@dataclasses.dataclass(frozen=True)
class Sinusoid:
    """Seed Fig. 3a: x(t) = centre + amplitude sin(2 pi t / period), y and z held; t is the
    seed's time, which starts at `start_s` (at rest at the sinusoid's low point for
    start_s = -period/4)."""

    centre_x_m: float = 0.6
    amplitude_m: float = 0.2
    period_s: float = 8.0
    y_m: float = 0.0
    z_m: float = -0.25
    start_s: float = -2.0

    def __call__(self, time_s: float):
        t = time_s + self.start_s
        w = 2 * np.pi / self.period_s
        x = self.centre_x_m + self.amplitude_m * np.sin(w * t)
        xd = self.amplitude_m * w * np.cos(w * t)
        xdd = -self.amplitude_m * w**2 * np.sin(w * t)
        return np.array([x, self.y_m, self.z_m]), np.array([xd, 0.0, 0.0]), np.array([xdd, 0.0, 0.0])


@dataclasses.dataclass(frozen=True)
class Quadrant:
    """Seed Fig. 3b: a quarter ellipse closed by its two radii, in a vertical plane through the
    base: from the corner C out along x by `a_m`, round the arc to C + b_m z, straight back down
    to C. The lines at `speed_m_per_s`, the arc at a constant angular rate of the same mean speed;
    the velocity jumps at the three corners. After `rest_s` at C, loops repeat."""

    corner_m: tuple = (0.5, 0.0, -0.35)
    a_m: float = 0.20
    b_m: float = 0.12
    speed_m_per_s: float = 0.1
    rest_s: float = 1.0

    @classmethod
    def with_peak_speed(cls, peak_speed_m_per_s: float, **fields) -> "Quadrant":
        """The quadrant whose commanded speed peaks at `peak_speed_m_per_s` (the seed's is
        0.1 pi m/s): the arc's, at the end of its long axis (`peak_speed_m_per_s`)."""
        a, b = fields.get("a_m", cls.a_m), fields.get("b_m", cls.b_m)
        return cls(**fields, speed_m_per_s=peak_speed_m_per_s * 0.5 * (a + b) / max(a, b))

    @property
    def peak_speed_m_per_s(self) -> float:
        """The largest commanded speed: on the arc at its long axis's end, w max(a, b), with
        w = speed / (0.5 (a + b)) (at least the lines' speed)."""
        return max(self.speed_m_per_s, self.speed_m_per_s * max(self.a_m, self.b_m) / (0.5 * (self.a_m + self.b_m)))

    @property
    def arc_s(self) -> float:
        return 0.5 * np.pi * 0.5 * (self.a_m + self.b_m) / self.speed_m_per_s

    @property
    def loop_s(self) -> float:
        return self.a_m / self.speed_m_per_s + self.arc_s + self.b_m / self.speed_m_per_s

    @property
    def corner_times_s(self) -> tuple:
        t1 = self.rest_s + self.a_m / self.speed_m_per_s
        return (self.rest_s, t1, t1 + self.arc_s)

    def __call__(self, time_s: float):
        C, v = np.asarray(self.corner_m, float), self.speed_m_per_s
        ex, ez = np.array([1.0, 0, 0]), np.array([0, 0, 1.0])
        zero = np.zeros(3)
        phase = rest_then_cycles(time_s, self.rest_s, self.loop_s)
        if phase is None:
            return C, zero, zero
        t = phase[1]
        t_line = self.a_m / v
        if t < t_line:
            return C + v * t * ex, v * ex, zero
        t -= t_line
        if t < self.arc_s:
            w = 0.5 * np.pi / self.arc_s
            phi = w * t
            X = C + self.a_m * np.cos(phi) * ex + self.b_m * np.sin(phi) * ez
            Xd = w * (-self.a_m * np.sin(phi) * ex + self.b_m * np.cos(phi) * ez)
            Xdd = -(w**2) * (self.a_m * np.cos(phi) * ex + self.b_m * np.sin(phi) * ez)
            return X, Xd, Xdd
        t -= self.arc_s
        return C + (self.b_m - v * t) * ez, -v * ez, zero


@dataclasses.dataclass(frozen=True)
class Probing:
    """Seed Figs. 5-6: from `start_m`, down `depth_m`, back up, then out along the radial
    direction (away from the base) by `step_m`; repeated. Each leg is a minimum-jerk move, so the
    descent's peak speed is 1.875 depth / down_s.

    The seed's raster: "once it reached the end of total desired radial travel, the base joint
    advanced and the robot repeated its periodic movement in the radial direction". With
    `cycles_per_row` > 0, the last cycle of each row of that many ends by turning the base by
    `base_advance_rad` (about the vertical through the base) instead of stepping out, and the
    next row steps the other way (in, then out again): a raster over the block."""

    start_m: tuple = (0.55, 0.0, -0.20)
    depth_m: float = 0.10
    step_m: float = 0.00667
    down_s: float = 1.0
    up_s: float = 1.0
    step_s: float = 0.4
    rest_s: float = 0.5
    cycles_per_row: int = 0  # 0: no raster, the steps go on out
    base_advance_rad: float = 0.02

    @property
    def cycle_s(self) -> float:
        return self.down_s + self.up_s + self.step_s

    def cycle_start_s(self, k: int) -> float:
        return self.rest_s + k * self.cycle_s

    def cycle_base(self, k: int):
        """Cycle k's starting point, and its last leg: (point, "radial" or "base", the leg's
        signed length: metres out along the radial, or the base's turn in radians)."""
        start = np.asarray(self.start_m, float)
        if self.cycles_per_row <= 0:
            return start + k * self.step_m * _radial(start), "radial", self.step_m
        row, within = divmod(k, self.cycles_per_row)
        outward = row % 2 == 0
        steps = within if outward else self.cycles_per_row - 1 - within
        point = _rotated_z(start + steps * self.step_m * _radial(start), row * self.base_advance_rad)
        if within == self.cycles_per_row - 1:
            return point, "base", self.base_advance_rad
        return point, "radial", self.step_m if outward else -self.step_m

    def __call__(self, time_s: float):
        start = np.asarray(self.start_m, float)
        down = np.array([0.0, 0.0, -1.0])
        phase = rest_then_cycles(time_s, self.rest_s, self.cycle_s)
        if phase is None:
            return start, np.zeros(3), np.zeros(3)
        k, t = phase
        base, last_leg, length = self.cycle_base(int(k))
        for leg_length, duration, direction in ((self.depth_m, self.down_s, down), (self.depth_m, self.up_s, -down)):
            if t < duration:
                s, s_dot, s_ddot = quintic_time_scaling(t, duration)
                return base + leg_length * s * direction, leg_length * s_dot * direction, leg_length * s_ddot * direction
            base = base + leg_length * direction
            t -= duration
        s, s_dot, s_ddot = quintic_time_scaling(min(t, self.step_s), self.step_s)
        if last_leg == "radial":
            radial = _radial(base)
            return base + length * s * radial, length * s_dot * radial, length * s_ddot * radial
        # The base joint turns by length * s: X = Rz(phi) X_0, X' = phi' e_z x X,
        # X'' = phi'' e_z x X + phi'^2 e_z x (e_z x X).
        X = _rotated_z(base, length * s)
        ez_x = np.array([-X[1], X[0], 0.0])
        rate, acceleration = length * s_dot, length * s_ddot
        return X, rate * ez_x, acceleration * ez_x - rate**2 * np.array([X[0], X[1], 0.0])


def _radial(point) -> np.ndarray:
    """The horizontal unit vector from the base's vertical axis out through `point`."""
    return np.array([point[0], point[1], 0.0]) / np.hypot(point[0], point[1])


def _rotated_z(point, angle_rad: float) -> np.ndarray:
    """`point` turned by `angle_rad` about the vertical through the base."""
    c, s = np.cos(angle_rad), np.sin(angle_rad)
    return np.array([c * point[0] - s * point[1], s * point[0] + c * point[1], point[2]])
