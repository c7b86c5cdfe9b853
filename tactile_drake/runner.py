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

from tactile_drake.diagrams import build_station
from tactile_drake.materials import danger_class
from tactile_drake.progress import ProgressBar
from tactile_drake.scenario import Scenario
from tactile_drake.station import Station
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


def _round(x, digits=6):
    if x is None:
        return None
    if isinstance(x, (str, bool)):
        return x
    if isinstance(x, (list, tuple, np.ndarray)):
        return [_round(v, digits) for v in x]
    x = float(x)
    return round(x, digits) if math.isfinite(x) else None


def press_summary(scenario: Scenario, station: Station, log: dict, status: str, rtf: float) -> dict:
    """The summary of a `press` run, in the DESIGN.md keys: contact is detected when the
    controller switches to pressing; the force figures are those of the hold."""
    summary = _common_contact_summary(scenario, station, log, status, rtf)
    t = log["time_s"]
    truth = log["contact_truth"]
    pressing = log["stage"][:, 0] == PRESS
    in_contact = truth[:, 3] > 0
    summary.update(
        contact_detected=bool(pressing.any()),
        first_contact_time_s=at_first(t, pressing),
        contact_force_setpoint_n=scenario.press.force_setpoint_n,
    )
    if in_contact.any():
        # The hold: the second half of the time spent pressing, once the force has settled.
        hold = np.flatnonzero(pressing & in_contact)
        hold = hold[len(hold) // 2 :] if len(hold) else np.flatnonzero(in_contact)
        summary["mean_contact_force_n"] = float(truth[hold, 3].mean())
        summary["contact_points_true_m"] = [truth[hold, 4:7].mean(axis=0).tolist()]
        k = true_stiffness_at(station, log, int(hold[-1]))
        summary["stiffness_true_n_per_m"] = k
        summary["classification_true"] = danger_class(k) if k is not None else None
    return summary


def _touched_object(station: Station, point_W):
    """The object whose centre is nearest the contact point (ground truth, for scoring)."""
    if not station.objects:
        return None
    distances = [np.linalg.norm(o.X_WO.translation() - point_W) for o in station.objects]
    return station.objects[int(np.argmin(distances))]


def true_surface_contact_point(station: Station, plant_state, centre_of_pressure, force_on_arm):
    """Where the contact's resultant meets the forearm's surface (ground truth, for scoring):
    the centre of pressure moved along the force's line of action to the forearm's radius. For a
    soft contact that wraps around the forearm, the centre of pressure itself lies inside it."""
    X = _forearm_pose_W(station, plant_state)
    elbow, axis = X.translation(), -X.rotation().col(2)
    direction = force_on_arm / np.linalg.norm(force_on_arm)
    # The line of action meets the axis (pressure on a cylinder acts through its axis).
    closest = centre_of_pressure - ((centre_of_pressure - elbow) @ direction) * direction
    on_axis = elbow + ((closest - elbow) @ axis) * axis
    return on_axis - station.arm.params.forearm_radius_m * direction


def _forearm_pose_W(station: Station, plant_state):
    """X_WF of the forearm at a logged plant state (ground truth, for scoring); its frame's -z
    points from the elbow along the forearm."""
    plant = station.plant
    context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(context, plant_state)
    return plant.EvalBodyPoseInWorld(context, plant.GetBodyByName("forearm", station.arm.model_instance))


def _on_forearm_tip(station: Station, X_WF, point_W) -> bool:
    """Whether a (true) contact point lies past the end of the forearm's side, on its rounded tip."""
    along = -(X_WF.inverse() @ np.asarray(point_W, dtype=float))[2]  # the forearm points along -z
    return bool(along > station.arm.params.forearm_length_m)


def at_first(values, mask):
    """The value (a time, a force) at the first sample where `mask` holds; None if it never does."""
    return float(values[np.argmax(mask)]) if mask.any() else None


def _common_contact_summary(scenario, station, log, status, rtf) -> dict:
    """The keys every task fills the same way: detection, the touching link, force figures."""
    t = log["time_s"]
    truth = log["contact_truth"]
    force = truth[:, 3]
    in_contact = force > 0
    flagged = log["contact_flags"].any(axis=1)
    flagged_momentum = log["momentum_contact_flags"].any(axis=1)
    summary = dict.fromkeys(SUMMARY_KEYS)
    summary.update(
        task=scenario.task,
        arm=scenario.arm,
        duration_s=scenario.duration_s,
        real_time_factor=rtf,
        contact_detected=bool(flagged.any()),
        first_contact_time_s=at_first(t, flagged),
        first_contact_time_true_s=at_first(t, in_contact),
        first_contact_time_momentum_s=at_first(t, flagged_momentum),
        first_impact_time_s=at_first(t, log["impact"][:, 0] > 0),
        # How hard the arm touched before it knew: the true force when each flag first rose.
        contact_force_at_detection_n=at_first(force, flagged),
        contact_force_at_detection_momentum_n=at_first(force, flagged_momentum),
        status=status,
    )
    if in_contact.any():
        dt = np.diff(t, prepend=t[0])
        body = int(np.bincount(truth[in_contact, 11].astype(int)).argmax())
        summary["contact_link"] = station.plant.get_body(BodyIndex(body)).name()
        summary["max_contact_force_n"] = float(force.max())
        summary["contact_impulse_n_s"] = float(np.sum(force * dt))
        summary["mean_contact_force_n"] = float(force[in_contact].mean())
    return summary


def true_stiffness_at(station: Station, log: dict, index: int, along_force: bool = False):
    """The probe-measured stiffness of the touched object at the true contact of sample `index`
    (ground truth, for scoring), along the surface normal or, with `along_force`, along the true
    contact force; None where the probe cannot bracket the window."""
    centroid = log["contact_truth"][index, 4:7]
    touched = _touched_object(station, centroid)
    if touched is None:
        return None
    X_WF = _forearm_pose_W(station, log["plant_state"][index])
    axis = X_WF.rotation().col(2)
    try:
        push = log["contact_truth"][index, :3] if along_force else None
        tip = _on_forearm_tip(station, X_WF, centroid)
        return probe_true_stiffness_n_per_m(touched, centroid, axis, push, tip=tip)
    except ValueError:
        return None


def stiffness_probe_summary(scenario: Scenario, station: Station, log: dict, status: str, rtf: float) -> dict:
    """The summary of a `stiffness_probe` run: the estimates beside the truth."""
    from tactile_drake.systems.contact_estimator import ESTIMATE

    summary = _common_contact_summary(scenario, station, log, status, rtf)
    estimate = log["estimate"]
    done = estimate[:, ESTIMATE["done"]] > 0
    summary["estimate_time_s"] = at_first(log["time_s"], done)
    if not done.any():
        return summary
    i = int(np.argmax(done))
    e = estimate[i]
    point = e[ESTIMATE["contact_point_x_m"] : ESTIMATE["contact_point_z_m"] + 1]
    centre_of_pressure = log["contact_truth"][i, 4:7]
    true_point = true_surface_contact_point(station, log["plant_state"][i], centre_of_pressure, log["contact_truth"][i, :3])
    k_true = true_stiffness_at(station, log, i)
    k_o = e[ESTIMATE["object_stiffness_n_per_m"]]
    summary.update(line_contact_summary(station, log))
    summary.update(
        stiffness_estimate_n_per_m=k_o,
        stiffness_true_n_per_m=k_true,
        classification="dangerous" if e[ESTIMATE["dangerous"]] else "safe",
        classification_true=danger_class(k_true) if k_true is not None else None,
        contact_points_estimated_m=[point.tolist()],
        contact_points_true_m=[true_point.tolist()],
        contact_point_error_m=float(np.linalg.norm(point - true_point)),
        contact_centre_of_pressure_m=centre_of_pressure.tolist(),
        object_rigid=bool(not np.isfinite(k_o)),
        contact_distance_m=e[ESTIMATE["contact_distance_m"]],
        total_stiffness_n_per_m=e[ESTIMATE["total_stiffness_n_per_m"]],
        arm_stiffness_n_per_m=e[ESTIMATE["arm_stiffness_n_per_m"]],
        delta_theta_rad=e[ESTIMATE["delta_theta_rad"]],
        delta_tau_nm=e[ESTIMATE["delta_tau_nm"]],
    )
    return summary


def line_contact_summary(station: Station, log: dict) -> dict:
    """The contact points of successive forearm lines (seed 000 III-C) against the truth at
    their times: where the resultant met the forearm's surface then."""
    packed = log.get("line_points")
    if packed is None or int(packed[0]) == 0:
        return {"contact_points_lines_m": None, "contact_point_lines_error_max_m": None}
    points = packed[1:].reshape(-1, 4)[: int(packed[0])]
    t = log["time_s"]
    errors = []
    for time_s, *point in points:
        i = min(int(np.searchsorted(t, time_s)), len(t) - 1)
        truth = log["contact_truth"][i]
        if truth[3] > 0:
            true = true_surface_contact_point(station, log["plant_state"][i], truth[4:7], truth[:3])
            errors.append(float(np.linalg.norm(np.asarray(point) - true)))
    return {
        "contact_points_lines_m": points[:, 1:].tolist(),
        "contact_point_lines_error_max_m": max(errors) if errors else None,
        "contact_point_lines_error_rms_m": float(np.sqrt(np.mean(np.square(errors)))) if errors else None,
    }


def _avoidance_summary(scenario, station, log, status, rtf):
    from tactile_drake.avoidance_summary import avoidance_summary

    return avoidance_summary(scenario, station, log, status, rtf)


SUMMARIES = {"press": press_summary, "stiffness_probe": stiffness_probe_summary, "tactile_avoidance": _avoidance_summary}


def run(scenario: Scenario, out_dir, meshcat=None, html_path=None, progress=True, plots=True) -> RunResult:
    """Runs `scenario` and writes `summary.json`, `log.npz` and plots into `out_dir`.

    Args:
        meshcat: a Meshcat to draw to live (and record), or None.
        html_path: where to save the recording as standalone HTML (needs `meshcat`).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    options = {}
    if scenario.task == "stiffness_probe":
        from tactile_drake.probe_calibration import arm_stiffness_scale

        scale = scenario.probe.arm_stiffness_scale or arm_stiffness_scale(scenario)
        options["arm_stiffness_scale"] = scale
    station = build_station(scenario, meshcat, **options)
    status, wall_s, context = simulate(station, scenario, progress)
    log = collect_log(station, context)
    sim_s = float(context.get_time())
    summary = SUMMARIES[scenario.task](scenario, station, log, status, sim_s / wall_s)
    summary.update(options)
    # Strict JSON: numbers rounded, an infinite stiffness (a rigid object) written as null.
    summary = {k: (v if isinstance(v, (str, bool)) or v is None else _round(v)) for k, v in summary.items()}
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2, allow_nan=False) + "\n")
    np.savez_compressed(out_dir / "log.npz", **log)
    if plots:
        from tactile_drake.plotting import PLOTS

        if scenario.task == "tactile_avoidance":
            from tactile_drake.outline import true_outlines_xz

            PLOTS[scenario.task](log, summary, out_dir, true_outlines_xz(station.objects))
        else:
            PLOTS[scenario.task](log, summary, out_dir)
    if html_path is not None and meshcat is not None:
        from tactile_drake.visualization import save_static_html

        save_static_html(meshcat, html_path)
    return RunResult(summary, log, station)
