"""Simulating a built station: the Simulator set-up with a progress bar, the check for a diverged
plant, and the loggers' data as arrays."""

import time

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator

from tactile_drake.progress import ProgressBar
from tactile_drake.station import Station


def simulate(station: Station, duration_s: float, seed: int, progress: bool = True):
    """Simulates `duration_s` from the station's default state, the noise seeded by `seed`.

    Returns (status, wall time in s, simulator context); status is ok, diverged (the plant's state
    went non-finite or the plant failed) or interrupted (Ctrl-C).
    """
    simulator = Simulator(station.diagram)
    context = simulator.get_mutable_context()
    station.diagram.SetRandomContext(context, RandomGenerator(seed))
    if station.visualizer is not None:
        station.visualizer.StartRecording(False)
    bar = ProgressBar(duration_s) if progress else None
    status = "ok"
    start = time.perf_counter()
    simulator.Initialize()
    plant_context = station.plant.GetMyContextFromRoot(context)
    chunk_s = max(duration_s / 100.0, 0.01)
    try:
        t = 0.0
        while t < duration_s - 1e-9:
            t = min(t + chunk_s, duration_s)
            simulator.AdvanceTo(t)
            if not np.all(np.isfinite(station.plant.GetPositionsAndVelocities(plant_context))):
                status = "diverged"
                break
            if bar:
                bar.update(t)
    except KeyboardInterrupt:
        status = "interrupted"
    except RuntimeError as e:
        status = "diverged"
        print(f"\nsimulation stopped: {str(e).splitlines()[0]}")
    finally:
        if bar:
            bar.close()
    wall_s = time.perf_counter() - start
    if station.visualizer is not None:
        station.visualizer.StopRecording()
        station.visualizer.PublishRecording()
    return status, wall_s, context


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
