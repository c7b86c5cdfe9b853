"""Simulating a built station: the Simulator with a progress bar and a monitor that ends the run
when its task is over or the plant diverged, and the loggers' data as arrays."""

import sys
import time

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import EventStatus

from tactile_drake.base.progress import simulated_time_bar
from tactile_drake.core.station import Station


# How long a run goes on after its task is over (the terminal stage first reached): the arm
# settles and the logs show it at rest.
SETTLE_S = 1.0


class StopRequest:
    """Set from a signal handler (SIGINT, SIGTERM: `tactile-drake run` installs them); the
    simulation's monitor then ends the run at its next step with status `interrupted`, so that the
    summary and the log up to that moment are written. A flag, not an exception raised wherever
    the signal lands."""

    def __init__(self):
        self.signal = None

    def __call__(self, signum, frame=None):
        self.signal = signum

    def is_set(self) -> bool:
        return self.signal is not None


STOP_REQUEST = StopRequest()

# No joint of these arms turns this fast (the motor sides' reflected rates included, the fastest
# commanded motion is under 5 rad/s): beyond it the simulation has diverged, finite or not.
MAX_JOINT_SPEED_RAD_PER_S = 200.0
# Nor does any carry this much kinetic energy: the heaviest, the WAM (about 25 kg), at 2 m/s
# throughout would carry 50 J; the elastic arm's rotors at their fastest commanded rate, under 1 J.
MAX_KINETIC_ENERGY_J = 1000.0
# The monitor tests the state and the task's end every this much simulated time, not after every
# step: a diverging state is caught 5 ms later at most, and a run ends `settle_s` after its task
# within 5 ms. Its checks cost about 60 us a step, a tenth of the plant's own.
MONITOR_CHECK_S = 0.005
_SUCCEEDED = EventStatus.Succeeded()


def divergence(state, num_positions: int, max_speed_rad_per_s: float = MAX_JOINT_SPEED_RAD_PER_S, kinetic_energy_j: float = 0.0, max_kinetic_energy_j: float = MAX_KINETIC_ENERGY_J):
    """Why the plant's state [q; v] (with its kinetic energy, J) cannot be physical, in a few
    words, or None."""
    state = np.asarray(state)
    if not np.isfinite(state).all() or not np.isfinite(kinetic_energy_j):
        return "the plant's state is not finite"
    speed = np.abs(state[num_positions:]).max(initial=0.0)
    if speed > max_speed_rad_per_s:
        return f"a joint turns at {speed:.3g} rad/s, beyond the {max_speed_rad_per_s:g} rad/s no arm here reaches"
    if kinetic_energy_j > max_kinetic_energy_j:
        return f"the arm's kinetic energy is {kinetic_energy_j:.3g} J, beyond the {max_kinetic_energy_j:g} J no arm here carries"
    return None


def simulate(station: Station, duration_s: float, seed: int, progress: bool = True, settle_s: float = SETTLE_S, simulator_config: SimulatorConfig | None = None):
    """Simulates from the station's default state, the noise seeded by `seed`, for `duration_s`
    at most: a monitor ends the run `settle_s` after the station's task is over (its `finished`
    test first holds), or as soon as the plant's state is not finite or not physical
    (`divergence`: a joint's speed or the kinetic energy beyond a bound no arm here reaches).

    Returns (status, wall time in s, simulator context); status is ok, diverged (the plant's state
    went non-finite or the plant failed) or interrupted (Ctrl-C, or `STOP_REQUEST` set by a
    signal). The context's time is where the run ended.
    """
    simulator = Simulator(station.diagram)
    if simulator_config is not None:  # the scenario's (its real-time rate, say)
        ApplySimulatorConfig(simulator_config, simulator)
    context = simulator.get_mutable_context()
    station.diagram.SetRandomContext(context, RandomGenerator(seed))
    if station.visualizer is not None:
        station.visualizer.StartRecording(False)
    bar = simulated_time_bar(duration_s) if progress else None
    plant_context = station.plant.GetMyContextFromRoot(context)
    monitor = _Monitor(station, plant_context, settle_s, bar, duration_s)
    simulator.set_monitor(monitor)
    status = "ok"
    start = time.perf_counter()
    try:
        simulator.Initialize()
        simulator.AdvanceTo(duration_s)
        status = monitor.status
    except KeyboardInterrupt:
        status = "interrupted"
    except RuntimeError as e:
        status = "diverged"
        print(f"\nsimulation stopped: {str(e).splitlines()[0]}")
    finally:
        if bar is not None:
            bar.update(context.get_time() - bar.n)
            bar.close()
    wall_s = time.perf_counter() - start
    if station.visualizer is not None:
        station.visualizer.StopRecording()
        station.visualizer.PublishRecording()
    return status, wall_s, context


class _Monitor:
    """The Simulator's monitor, called after every step and testing every MONITOR_CHECK_S: stops
    the run where the plant's state is not finite or not physical (its speed or kinetic energy
    beyond `divergence`'s bounds), or `settle_s` after the task is over; moves the progress bar
    on."""

    def __init__(self, station: Station, plant_context, settle_s: float, bar, duration_s: float):
        self._plant, self._plant_context = station.plant, plant_context
        self._diagram = station.diagram
        self._finished = station.finished
        self._settle_s = settle_s
        self._bar = bar
        self._bar_step_s = max(duration_s / 100.0, 0.01)
        self._next_bar_s = self._bar_step_s
        self._next_check_s = 0.0
        self.finished_at_s = None
        self.status = "ok"

    def __call__(self, root_context):
        t = root_context.get_time()
        if t < self._next_check_s:
            return _SUCCEEDED
        self._next_check_s = t + MONITOR_CHECK_S - 1e-9
        if self._bar is not None and t >= self._next_bar_s:
            self._bar.update(t - self._bar.n)
            self._next_bar_s = t + self._bar_step_s
        if STOP_REQUEST.is_set():
            self.status = "interrupted"
            return EventStatus.ReachedTermination(self._diagram, "stopped by a signal")
        state = self._plant.GetPositionsAndVelocities(self._plant_context)
        energy = self._plant.CalcKineticEnergy(self._plant_context) if np.isfinite(state).all() else np.nan
        reason = divergence(state, self._plant.num_positions(), kinetic_energy_j=energy)
        if reason is not None:
            self.status = "diverged"
            print(f"\nsimulation stopped at {t:.3f} s: {reason}", file=sys.stderr)
            return EventStatus.ReachedTermination(self._diagram, reason)
        if self._finished is not None:
            if self.finished_at_s is None and self._finished(root_context):
                self.finished_at_s = t
            if self.finished_at_s is not None and t >= self.finished_at_s + self._settle_s - 1e-9:
                return EventStatus.ReachedTermination(self._diagram, "the task is over")
        return EventStatus.Succeeded()


def collect_log(station: Station, context) -> dict:
    """The loggers' data as arrays: `time_s` and one (samples x width) array per signal; and the
    final value of each of the station's `final_ports`."""
    log = {}
    for name, logger in station.loggers.items():
        data = logger.FindLog(context)
        log.setdefault("time_s", data.sample_times().copy())
        log[name] = data.data().T.copy()
    for name, port in station.final_ports.items():
        system = port.get_system()
        log[name] = port.Eval(system.GetMyContextFromRoot(context)).copy()
    return log
