"""The torque ramp that measures a joint's Coulomb friction (seed 001 section 3.2)."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from tactile_drake.arms.wam import ACTIVE_JOINTS


class CoulombRamp(LeafSystem):
    """Holds the arm at `hold_angles_rad` (the three controlled joints) with a stiff joint PD
    (gains per controlled joint), then, from `hold_s` on, drives
    one controlled joint open loop: the PD's torque at that moment (which carries the joint's
    load, gravity included, to within its friction) plus `direction` * `step_nm` more every
    `step_period_s` (0.2 N m/s by default: the seed's 1e-4 N m steps, their pace ours). The
    other joints stay held. The ramp ends when the joint has turned
    `stop_rad` from where it was (the seed: steps of 1e-4 N m until 2 degrees).

    Input ports:
        joint_angles_rad, joint_velocities_rad_per_s: the encoders (4 each).
    Output ports:
        actuation_nm: the four joint torques (N m).
        ramp: [the ramped joint's torque (N m), its turn since the ramp began (rad), done (0/1)].
    """

    def __init__(self, joint: int, direction: float, hold_angles_rad, stiffness_nm_per_rad, damping_nm_s_per_rad,
                 hold_s: float = 0.5, step_nm: float = 1e-4, step_period_s: float = 0.0005, stop_rad: float = np.radians(2.0),
                 update_period_s: float = 0.001):
        super().__init__()
        self._index = ACTIVE_JOINTS[joint]
        self._direction = float(np.sign(direction))
        self._hold = np.zeros(4)
        self._hold[ACTIVE_JOINTS] = hold_angles_rad
        self._kp, self._kd = np.asarray(stiffness_nm_per_rad, float), np.asarray(damping_nm_s_per_rad, float)
        self._hold_s, self._step_nm, self._step_s, self._stop = hold_s, step_nm, step_period_s, stop_rad
        self._angles = self.DeclareVectorInputPort("joint_angles_rad", 4)
        self._rates = self.DeclareVectorInputPort("joint_velocities_rad_per_s", 4)
        # [started, start time (s), start torque (N m), start angle (rad), done]
        self._latch = self.DeclareDiscreteState(5)
        # The staircase is a function of time; the latch and the stop are checked every
        # `update_period_s` (the plant's step, which is what samples the torque).
        self.DeclarePeriodicDiscreteUpdateEvent(update_period_s, 0.0, self._update)
        depends = {self._angles.ticket(), self._rates.ticket(), self.xd_ticket(), self.time_ticket()}
        self.DeclareVectorOutputPort("actuation_nm", 4, self._calc_actuation, depends)
        self.DeclareVectorOutputPort("ramp", 3, self._calc_ramp, depends)

    def _pd(self, context):
        q, qd = self._angles.Eval(context), self._rates.Eval(context)
        torque = np.zeros(4)  # the roll's zero: the plant's PD holds it
        torque[ACTIVE_JOINTS] = self._kp * (self._hold - q)[ACTIVE_JOINTS] - self._kd * qd[ACTIVE_JOINTS]
        return torque

    def _ramp_torque(self, context, latch) -> float:
        steps = np.floor((context.get_time() - latch[1]) / self._step_s + 1e-9)
        return latch[2] + self._direction * self._step_nm * steps

    def _update(self, context, discrete_state):
        latch = context.get_discrete_state(self._latch).value().copy()
        t = context.get_time()
        if not latch[0] and t >= self._hold_s - 1e-9:
            latch[:4] = [1.0, t, self._pd(context)[self._index], self._angles.Eval(context)[self._index]]
        elif latch[0] and abs(self._angles.Eval(context)[self._index] - latch[3]) >= self._stop:
            latch[4] = 1.0
        discrete_state.get_mutable_vector(self._latch).SetFromVector(latch)

    def _calc_actuation(self, context, output):
        torque = self._pd(context)
        latch = context.get_discrete_state(self._latch).value()
        if latch[0]:
            torque[self._index] = self._ramp_torque(context, latch)
        output.SetFromVector(torque)

    def _calc_ramp(self, context, output):
        latch = context.get_discrete_state(self._latch).value()
        if not latch[0]:
            output.SetFromVector([0.0, 0.0, 0.0])
            return
        turn = self._angles.Eval(context)[self._index] - latch[3]
        output.SetFromVector([self._ramp_torque(context, latch), turn, latch[4]])


def breakaway_torque_nm(ramp_log, onset_rad: float = np.radians(0.1)) -> float:
    """The ramp's torque where the joint began to slide: the first sample turned `onset_rad` past
    where the ramp began (beyond the bristles' presliding give, S / k <= 0.033 degrees). The 2
    degree mark, where the ramp stops, comes 0.1-0.2 N m later at 0.2 N m/s, as the joint
    accelerates against its viscous friction, about sqrt(2 V theta r) past the level; the onset
    is the friction level to within 2-6 %. NaN if the joint never moved."""
    ramp_log = np.asarray(ramp_log)
    moved = np.abs(ramp_log[:, 1]) >= onset_rad
    return float(ramp_log[np.argmax(moved), 0]) if moved.any() else float("nan")


def stop_torque_nm(ramp_log, stop_rad: float = np.radians(2.0)) -> float:
    """The ramp's torque where the joint had turned `stop_rad` (the seed's reading: "steps of
    1e-4 N m until 2 degrees"): `breakaway_torque_nm` at that turn, which carries the
    acceleration's share past the friction level. NaN if the joint never got there."""
    return breakaway_torque_nm(ramp_log, onset_rad=stop_rad - 1e-9)
