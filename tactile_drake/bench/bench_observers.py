"""Benchmarks: `tactile-drake bench observers` compares the gravity and the momentum observer
over a sweep of arm speeds (false detections in free motion with accelerations, detection
latency on contact). Ratios measured side by side in one run; nothing here is a timed test."""

import copy
import json
from pathlib import Path

import numpy as np

from tactile_drake.base.plotting import pyplot, save_figure
from tactile_drake.tasks.scenario_file import load_scenario_text

# Free motion at twice the stiffness-probe example's speed: shoulder roll and elbow swing 10
# degrees with a 10 s period (peak 6.3 deg/s, the probe's 3 deg/s is constant; 0.07 rad/s^2); a
# speed factor f divides the period (f times the speed, f^2 times the acceleration).
FREE_MOTION = """
arm: tsetserukou
task: stiffness_probe
duration_s: 10.0
objects: []
probe:
  start_angles_deg: [30, 0, 0, 45]
  motion: sinusoid
  amplitude_deg: [10, 0, 0, 10]
  period_s: 10.0
  arm_stiffness_scale: 1.0
"""


def _rising_edges(flags) -> int:
    any_flag = np.asarray(flags).any(axis=1).astype(int)
    return int(np.sum(np.diff(any_flag, prepend=0) > 0))


def observer_benchmark(speed_factors=(1, 2, 3, 4), contact_scenario=None, progress=print) -> list:
    """One row per speed factor: false detections of each observer in 10 s of free motion, and
    each one's detection latency after the first true contact of the probe scenario driven at
    f times its speed."""
    from tactile_drake.core.scoring import at_first, true_force_n
    from tactile_drake.core.simulation import collect_log, simulate
    from tactile_drake.tasks.stiffness_probe import build_stiffness_probe

    rows = []
    for f in speed_factors:
        free = load_scenario_text(FREE_MOTION)
        free.spec.period_s = 10.0 / f
        station = build_stiffness_probe(free)
        _, _, context = simulate(station, free.duration_s, free.seed, progress=False)
        log = collect_log(station, context)
        row = {
            "speed_factor": f,
            "peak_speed_deg_per_s": 10.0 * 2 * np.pi / free.spec.period_s,
            "false_detections_gravity": _rising_edges(log["contact_flags"]),
            "false_detections_momentum": _rising_edges(log["momentum_contact_flags"]),
            "max_free_error_gravity_nm": float(np.abs(log["external_torque_nm"]).max()),
            "max_free_error_momentum_nm": float(np.abs(log["momentum_external_torque_nm"]).max()),
        }
        if contact_scenario is not None:
            probe = copy.deepcopy(contact_scenario)
            probe.spec.velocity_deg_per_s = [v * f for v in probe.spec.velocity_deg_per_s]
            probe.spec.arm_stiffness_scale = probe.spec.arm_stiffness_scale or 1.0
            station = build_stiffness_probe(probe)
            _, _, context = simulate(station, probe.duration_s, probe.seed, progress=False)
            log = collect_log(station, context)
            t = log["time_s"]
            force = true_force_n(log)
            true = at_first(t, force > 0)
            for name, key in (("gravity", "contact_flags"), ("momentum", "momentum_contact_flags")):
                mask = log[key].any(axis=1)
                flagged = at_first(t, mask)
                row[f"latency_{name}_s"] = None if flagged is None or true is None else flagged - true
                # The true force when the flag rose: how hard the arm touched before it knew.
                row[f"force_at_detection_{name}_n"] = at_first(force, mask)
        rows.append(row)
        progress(f"speed x{f}: {row}")
    return rows


def write_observer_benchmark(rows, out_dir) -> Path:
    """Writes bench_observers.json and a plot of false detections and latency against speed."""
    import matplotlib

    matplotlib.use("Agg")
    plt = pyplot()

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_observers.json").write_text(json.dumps(rows, indent=2) + "\n")
    speed = [r["peak_speed_deg_per_s"] for r in rows]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for name, style in (("gravity", "C0o-"), ("momentum", "C1s-")):
        axes[0].plot(speed, [r[f"false_detections_{name}"] for r in rows], style, label=f"{name} observer")
        if f"latency_{name}_s" in rows[0]:
            axes[1].plot(
                [r["speed_factor"] for r in rows],
                [1000 * (r[f"latency_{name}_s"] if r[f"latency_{name}_s"] is not None else np.nan) for r in rows],
                style,
                label=f"{name} observer",
            )
    axes[0].set_xlabel("peak joint speed in free motion [deg/s]")
    axes[0].set_ylabel("false detections in 10 s")
    axes[0].legend()
    axes[1].set_xlabel("probe speed factor")
    axes[1].set_ylabel("detection latency [ms]")
    axes[1].legend()
    path = save_figure(fig, out / "bench_observers.png", dpi=100)
    return path
