"""Injects the scenario's sensor faults between the sensors and everything that reads them."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from tactile_drake.hardware.sensor_faults import ENCODER_FAULTS, fault_active, fault_random, faulty_torque_nm, sample_index
from tactile_drake.hardware.sensor_model import TorqueSensorModel


class SensorFaults(LeafSystem):
    """The torque sensors' readings and the motor encoders' angles and rates as the controllers
    get them, with the scenario's faults (`scenario.FaultSpec`, `tactile_drake/hardware/sensor_faults.py`)
    applied from each one's start. Before a fault starts its channel passes unchanged. The
    station puts this block in only when the scenario has faults, so a run without them has the
    diagram it always had. It is ground truth's side: nothing downstream sees which fault it
    injects, only the readings.

    The outputs are direct feedthrough of the inputs; the discrete state keeps the previous
    sample of each (faulty) channel, updated every `period_s`, for a stuck sensor, a lost sample
    and a stopped encoder to repeat.

    Input ports:
        measured_torque_nm: the torque sensors' readings, N m, one per joint.
        motor_angles_rad: the motor encoders' angles, rad.
        motor_velocities_rad_per_s: the encoders' rates, rad/s.
    Output ports:
        measured_torque_nm: the readings with the faults, N m.
        motor_angles_rad: the angles with the faults, rad.
        motor_velocities_rad_per_s: the rates, 0 where an encoder has stopped, rad/s.
    """

    def __init__(self, faults, sensor: TorqueSensorModel, seed: int, period_s: float = 0.001):
        super().__init__()
        n = len(sensor.full_scale_nm)
        self._faults = list(faults)
        self._seed = seed
        self._period_s = period_s
        noise_nm = sensor.noise_fraction * np.asarray(sensor.full_scale_nm)
        self._sensor = [(float(fs), float(sigma), float(lsb)) for fs, sigma, lsb in zip(sensor.full_scale_nm, noise_nm, sensor.resolution_nm())]
        self._torque_in = self.DeclareVectorInputPort("measured_torque_nm", n)
        self._angles_in = self.DeclareVectorInputPort("motor_angles_rad", n)
        self._rates_in = self.DeclareVectorInputPort("motor_velocities_rad_per_s", n)
        # The previous sample of each faulty channel: [torques (n), angles (n)].
        self._held = self.DeclareDiscreteState(2 * n)
        self._n = n
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._hold)
        # Each reading passes its input, the held sample or a fault's own value in (the time says
        # which faults act).
        held = {self.xd_ticket(), self.time_ticket()}
        self._torque_out = self.DeclareVectorOutputPort("measured_torque_nm", n, self._calc_torque, {self._torque_in.ticket()} | held)
        self._angles_out = self.DeclareVectorOutputPort("motor_angles_rad", n, self._calc_angles, {self._angles_in.ticket()} | held)
        self.DeclareVectorOutputPort("motor_velocities_rad_per_s", n, self._calc_rates, {self._rates_in.ticket()} | held)

    def _active(self, t, kinds_in: bool):
        """(index, fault) of the faults acting at `t` on the encoders (`kinds_in`) or the torques."""
        return [(i, f) for i, f in enumerate(self._faults) if (f.kind in ENCODER_FAULTS) == kinds_in and fault_active(f.start_s, t)]

    def _calc_torque(self, context, output: BasicVector):
        t = context.get_time()
        torque = np.array(self._torque_in.Eval(context))
        held = context.get_discrete_state(self._held).value()[: self._n]
        sample = sample_index(t, self._period_s)
        for i, fault in self._active(t, False):
            j = fault.joint
            torque[j] = faulty_torque_nm(
                fault.kind, torque[j], held[j], t, fault.start_s, fault, self._sensor[j], lambda i=i: fault_random(self._seed, i, sample)
            )
        output.SetFromVector(torque)

    def _calc_angles(self, context, output: BasicVector):
        angles = np.array(self._angles_in.Eval(context))
        held = context.get_discrete_state(self._held).value()[self._n :]
        for _, fault in self._active(context.get_time(), True):
            angles[fault.joint] = held[fault.joint]
        output.SetFromVector(angles)

    def _calc_rates(self, context, output: BasicVector):
        rates = np.array(self._rates_in.Eval(context))
        for _, fault in self._active(context.get_time(), True):
            rates[fault.joint] = 0.0
        output.SetFromVector(rates)

    def _hold(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._held).SetFromVector(
            np.concatenate([self._torque_out.Eval(context), self._angles_out.Eval(context)])
        )
