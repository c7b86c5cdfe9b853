"""Runs a scenario: build its diagram, simulate with a progress bar, write the summary, log, plots."""

import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np
from pydrake.common import RandomGenerator
from pydrake.multibody.tree import BodyIndex
from pydrake.systems.analysis import Simulator

from tactile_drake.diagrams import Station, build_station
from tactile_drake.materials import danger_class
from tactile_drake.progress import ProgressBar
from tactile_drake.scenario import Scenario
from tactile_drake.systems.press_controller import PRESS
from tactile_drake.truth import probe_true_stiffness_n_per_m

# Every summary.json has these keys (DESIGN.md); null where the task has no such figure.
SUMMARY_KEYS = (
    "task",
    "arm",
    "duration_s",
    "real_time_factor",
    "contact_detected",
    "first_contact_time_s",
    "contact_link",
    "stiffness_estimate_n_per_m",
    "stiffness_true_n_per_m",
    "classification",
    "classification_true",
    "contact_points_estimated_m",
    "contact_points_true_m",
    "contour_estimated_m",
    "contour_error_max_m",
    "contour_error_rms_m",
    "target_reached",
    "final_position_error_m",
    "max_contact_force_n",
    "contact_impulse_n_s",
    "mean_contact_force_n",
    "contact_force_setpoint_n",
    "rms_tracking_error_m",
    "status",
)


@dataclasses.dataclass
class RunResult:
    summary: dict
    log: dict  # signal name -> array, with "time_s"
    station: Station


def simulate(station: Station, scenario: Scenario, progress: bool = True, meshcat=None):
    """Simulates `scenario.duration_s`; returns (status, wall time in s, simulator context)."""
    simulator = Simulator(station.diagram)
    context = simulator.get_mutable_context()
    station.diagram.SetRandomContext(context, RandomGenerator(scenario.seed))
    if station.visualizer is not None:
        station.visualizer.StartRecording(False)
    bar = ProgressBar(scenario.duration_s) if progress else None
    status = "ok"
    start = time.perf_counter()
    simulator.Initialize()
    plant_context = station.plant.GetMyContextFromRoot(context)
    chunk_s = max(scenario.duration_s / 100.0, 0.01)
    try:
        t = 0.0
        while t < scenario.duration_s - 1e-9:
            t = min(t + chunk_s, scenario.duration_s)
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
    """The loggers' data as arrays: `time_s` and one (samples x width) array per signal."""
    log = {}
    for name, logger in station.loggers.items():
        data = logger.FindLog(context)
        log.setdefault("time_s", data.sample_times().copy())
        log[name] = data.data().T.copy()
    return log


def _round(x, digits=6):
    if x is None:
        return None
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_round(v, digits) for v in x]
    x = float(x)
    return round(x, digits) if math.isfinite(x) else None


def press_summary(scenario: Scenario, station: Station, log: dict, status: str, rtf: float) -> dict:
    """The summary of a `press` run, in the DESIGN.md keys."""
    t = log["time_s"]
    truth = log["contact_truth"]
    force = truth[:, 3]
    in_contact = force > 0
    pressing = log["stage"][:, 0] == PRESS
    summary = dict.fromkeys(SUMMARY_KEYS)
    summary.update(
        task=scenario.task,
        arm=scenario.arm,
        duration_s=scenario.duration_s,
        real_time_factor=rtf,
        contact_detected=bool(pressing.any()),
        first_contact_time_s=float(t[np.argmax(pressing)]) if pressing.any() else None,
        first_contact_time_true_s=float(t[np.argmax(in_contact)]) if in_contact.any() else None,
        contact_force_setpoint_n=scenario.press.force_setpoint_n,
        status=status,
    )
    if in_contact.any():
        dt = np.diff(t, prepend=t[0])
        body = int(np.bincount(truth[in_contact, 11].astype(int)).argmax())
        summary["contact_link"] = station.plant.get_body(BodyIndex(body)).name()
        summary["max_contact_force_n"] = float(force.max())
        summary["contact_impulse_n_s"] = float(np.sum(force * dt))
        # The hold: the second half of the time spent pressing, once the force has settled.
        hold = np.flatnonzero(pressing & in_contact)
        hold = hold[len(hold) // 2 :] if len(hold) else np.flatnonzero(in_contact)
        summary["mean_contact_force_n"] = float(force[hold].mean())
        centroid = truth[hold, 4:7].mean(axis=0)
        summary["contact_points_true_m"] = [centroid.tolist()]
        touched = _touched_object(station, centroid)
        if touched is not None:
            axis = _forearm_axis_W(station, log["plant_state"][hold[-1]])
            try:
                k = probe_true_stiffness_n_per_m(touched, centroid, axis)
                summary["stiffness_true_n_per_m"] = k
                summary["classification_true"] = danger_class(k)
            except ValueError:
                pass  # the probe could not bracket the window here (an edge, or too soft)
    return {k: (_round(v) if not isinstance(v, (str, bool)) else v) for k, v in summary.items()}


def _touched_object(station: Station, point_W):
    """The object whose centre is nearest the contact point (ground truth, for scoring)."""
    if not station.objects:
        return None
    distances = [np.linalg.norm(o.X_WO.translation() - point_W) for o in station.objects]
    return station.objects[int(np.argmin(distances))]


def _forearm_axis_W(station: Station, plant_state) -> np.ndarray:
    plant = station.plant
    context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(context, plant_state)
    forearm = plant.GetBodyByName("forearm", station.arm.model_instance)
    return plant.EvalBodyPoseInWorld(context, forearm).rotation().col(2)


SUMMARIES = {"press": press_summary}


def run(scenario: Scenario, out_dir, meshcat=None, html_path=None, progress=True, plots=True) -> RunResult:
    """Runs `scenario` and writes `summary.json`, `log.npz` and plots into `out_dir`.

    Args:
        meshcat: a Meshcat to draw to live (and record), or None.
        html_path: where to save the recording as standalone HTML (needs `meshcat`).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    station = build_station(scenario, meshcat)
    status, wall_s, context = simulate(station, scenario, progress)
    log = collect_log(station, context)
    sim_s = float(context.get_time())
    summary = SUMMARIES[scenario.task](scenario, station, log, status, sim_s / wall_s)
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    np.savez_compressed(out_dir / "log.npz", **log)
    if plots:
        from tactile_drake.plotting import PLOTS

        PLOTS[scenario.task](log, summary, out_dir)
    if html_path is not None and meshcat is not None:
        from tactile_drake.visualization import save_static_html

        save_static_html(meshcat, html_path)
    return RunResult(summary, log, station)
