"""Seed 001's experiments on the simulated WAM, and the comparison with the stiff controllers a
Drake user would pick: every run of `examples/minimum_impedance.py`, its JSON figures and the
figures to lay beside the seed's Figs. 3-6."""

import copy
from pathlib import Path

import numpy as np

from tactile_drake.base.plotting import pyplot
from tactile_drake.world.object_spec import CustomMaterial
from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.identification.wam_experiments import identify
from tactile_drake.runs.hard_block_study import hard_block_figures, hard_block_runs, plot_hard_block
from tactile_drake.runs.runner import read_run, run
from tactile_drake.tasks.minimum_impedance import COMPONENTS, experiment_target, filtered_force_n, tip_trajectory

SWEEP_STIFFNESS_N_PER_M = (5.0, 10.0, 25.0, 50.0, 125.0)  # the sinusoid's, 25 times
# The probing's, 50 times (the seed's Fig. 5 compares two 25 times apart). Below about 30 N/m the
# spring's pull at the block (K times the 8 cm the target goes past it, under 2.5 N) is within
# what the joints' stiction can hold, so the quasi-static force there is set by the stiction's
# history more than by K; the impulse's line comes from the stiffer half.
PROBING_STIFFNESS_N_PER_M = (5.0, 10.0, 25.0, 50.0, 125.0, 250.0)


def linear_fit(x, y):
    """Least-squares line y = slope x + intercept and its R^2."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    slope, intercept = np.polyfit(x, y, 1)
    residual = y - (slope * x + intercept)
    return float(slope), float(intercept), float(1.0 - residual @ residual / ((y - y.mean()) @ (y - y.mean())))


# The block's stiffness, N/m, 10 times either side of the wood's (nominal, on the reference
# block): the probing at the shipped K against each.
BLOCK_STIFFNESS_N_PER_M = (856.29, 2707.8, 8562.9, 27078.0, 85629.0)
# The raster's rows: the seed gives no count; three cycles a row (20 mm out) and two rows.
RASTER_CYCLES_PER_ROW = 3
RASTER_ROWS = 2


def _raster(probing):
    scenario = _variant(probing, probe_cycles_per_row=RASTER_CYCLES_PER_ROW)
    scenario.duration_s = experiment_target(scenario).cycle_start_s(RASTER_ROWS * RASTER_CYCLES_PER_ROW) + 0.1
    return scenario


def _block_of_stiffness(probing, stiffness_n_per_m: float):
    """The probing against a block of the given (nominal) stiffness, its place and shape kept."""
    scenario = copy.deepcopy(probing)
    scenario.objects[0].material = CustomMaterial(stiffness_n_per_m)
    return scenario


def _variant(base, **changes):
    scenario = copy.deepcopy(base)
    for key, value in changes.items():
        setattr(scenario.spec, key, value)
    return scenario


def run_study(scenarios_dir: Path, out_dir: Path, say=print, resume: bool = False) -> tuple:
    """Every run of the study; returns (the JSON figures, {name: RunResult}, {name: Scenario}).
    With `resume`, a run already written whole under `out_dir` is read back, not run again."""
    sinusoid = load_scenario(scenarios_dir / "wam_sinusoid.yaml")
    quadrant = load_scenario(scenarios_dir / "wam_quadrant.yaml")
    probing = load_scenario(scenarios_dir / "wam_probing.yaml")
    hard_block = load_scenario(scenarios_dir / "wam_probing_hard_block.yaml")
    say("identifying the arm (torque ramps, excitation) ...")
    found = identify(sinusoid.plant_config.time_step)
    runs = {f"sinusoid_k{k:g}": _variant(sinusoid, stiffness_n_per_m=k) for k in SWEEP_STIFFNESS_N_PER_M}
    runs.update(
        sinusoid_noisy_model=_variant(sinusoid, model="identified_noisy"),
        sinusoid_no_acceleration_feedforward=_variant(sinusoid, acceleration_feedforward=False),
        sinusoid_friction_on_measured=_variant(sinusoid, friction_feedforward="measured"),
        sinusoid_inverse_dynamics=_variant(sinusoid, controller="inverse_dynamics"),
        sinusoid_joint_pd=_variant(sinusoid, controller="joint_pd"),
        quadrant=quadrant,
        # The seed's rerun at higher speed ("essentially unchanged"): the sinusoid at twice its speed.
        sinusoid_fast=_variant(sinusoid, sinusoid_period_s=0.5 * sinusoid.spec.sinusoid_period_s),
        # The seed's raster: two rows of RASTER_CYCLES_PER_ROW probing cycles, the base advanced between.
        probing_raster=_raster(probing),
        probing_inverse_dynamics=_variant(probing, controller="inverse_dynamics"),
        probing_joint_pd=_variant(probing, controller="joint_pd"),
    )
    runs.update({f"probing_k{k:g}": _variant(probing, stiffness_n_per_m=k) for k in PROBING_STIFFNESS_N_PER_M})
    # The law as the seed prints it (no acceleration feed-forward, friction on the measured rates).
    runs.update(sinusoid_printed=_variant(sinusoid, law="printed"), quadrant_printed=_variant(quadrant, law="printed"))
    runs.update({f"probing_printed_k{k:g}": _variant(probing, stiffness_n_per_m=k, law="printed") for k in PROBING_STIFFNESS_N_PER_M})
    runs.update({f"probing_block_{k:g}": _block_of_stiffness(probing, k) for k in BLOCK_STIFFNESS_N_PER_M})
    runs.update(hard_block_runs(hard_block))
    results = {}
    for i, (name, scenario) in enumerate(runs.items()):
        done = read_run(out_dir / name) if resume else None
        say(f"[{i + 1}/{len(runs)}] {name} {'(read back)' if done else '...'}")
        results[name] = done or run(scenario, out_dir / name, progress=False, plots=False)
    s = {name: r.summary for name, r in results.items()}
    laws = {"law_corrected": law_figures(s, ""), "law_printed": law_figures(s, "_printed")}
    corrected = laws["law_corrected"]  # the default law's figures are also the top level's
    low = [k for k in PROBING_STIFFNESS_N_PER_M if k <= 125.0]
    r2_low = linear_fit(low, [corrected["impulse_by_k_n_s"][f"{k:g}"] for k in low])[2]
    # The stiff controllers against minimum impedance at the shipped scenario's K.
    ours = s["probing_k{:g}".format(probing.spec.stiffness_n_per_m)]["impulse_per_cycle_n_s"]
    base = s["sinusoid_k5"]
    figures = {
        "identification_base_max_rel_error": base["identification_base_max_rel_error"],
        "identification_base_max_rel_error_noisy": base["identification_base_max_rel_error_noisy"],
        "identification_gravity_max_rel_error_noisy": base["identification_gravity_max_rel_error_noisy"],
        "coulomb_max_rel_error": base["coulomb_max_rel_error"],
        "coulomb_fit_max_rel_error": base["coulomb_fit_max_rel_error"],
        "ramp_coulomb_nm": found.ramp_coulomb_nm.tolist(),
        "ramp_coulomb_at_2deg_nm": found.ramp_coulomb_at_stop_nm.tolist(),
        "coulomb_at_2deg_max_rel_error": base.get("coulomb_at_2deg_max_rel_error"),  # absent from runs read back from before it
        "sinusoid_rms_error_m": corrected["sinusoid_rms_error_m"],
        "sinusoid_rms_error_noisy_model_m": s["sinusoid_noisy_model"]["rms_tracking_error_m"],
        "sinusoid_rms_error_no_acceleration_feedforward_m": s["sinusoid_no_acceleration_feedforward"]["rms_tracking_error_m"],
        "sinusoid_rms_error_friction_on_measured_m": s["sinusoid_friction_on_measured"]["rms_tracking_error_m"],
        "sinusoid_rms_error_by_k": {f"{k:g}": s[f"sinusoid_k{k:g}"]["rms_tracking_error_m"] for k in SWEEP_STIFFNESS_N_PER_M},
        "quadrant_rms_error_m": corrected["quadrant_rms_error_m"],
        "quadrant_corner_errors_m": corrected["quadrant_corner_errors_m"],
        "quadrant_peak_speed_m_per_s": s["quadrant"]["quadrant_peak_speed_m_per_s"],
        "high_speed_sinusoid_rms_error_m": s["sinusoid_fast"]["rms_tracking_error_m"],
        "high_speed_sinusoid_peak_speed_m_per_s": s["sinusoid_fast"]["sinusoid_peak_speed_m_per_s"],
        "impact_peak_by_block_stiffness_n": {f"{k:g}": s[f"probing_block_{k:g}"]["impact_peak_force_n"] for k in BLOCK_STIFFNESS_N_PER_M},
        "impulse_by_block_stiffness_n_s": {f"{k:g}": s[f"probing_block_{k:g}"]["impulse_per_cycle_n_s"] for k in BLOCK_STIFFNESS_N_PER_M},
        "raster_cycles": s["probing_raster"]["raster_cycles"],
        "raster_impulse_by_cycle_n_s": s["probing_raster"]["impulse_by_cycle_n_s"],
        "raster_impact_peak_by_cycle_n": s["probing_raster"]["impact_peak_by_cycle_n"],
        "torque_rms_nm": {name: base["torque_rms_nm"][name] for name in ("gravity", "friction", "pd")},
        **{key: corrected[key] for key in ("impact_peak_force_by_k_n", "force_after_impact_by_k_n", "impulse_by_k_n_s", "impulse_stiffness_r2", "impulse_intercept_n_s")},
        "impulse_stiffness_r2_up_to_125_n_per_m": r2_low,
        "impulse_inverse_dynamics_n_s": s["probing_inverse_dynamics"]["impulse_per_cycle_n_s"],
        "impulse_pd_n_s": s["probing_joint_pd"]["impulse_per_cycle_n_s"],
        "impulse_ratio_vs_inverse_dynamics": s["probing_inverse_dynamics"]["impulse_per_cycle_n_s"] / ours,
        "impulse_ratio_vs_pd": s["probing_joint_pd"]["impulse_per_cycle_n_s"] / ours,
        "impact_peak_inverse_dynamics_n": s["probing_inverse_dynamics"]["impact_peak_force_n"],
        "impact_peak_pd_n": s["probing_joint_pd"]["impact_peak_force_n"],
        "sinusoid_rms_error_inverse_dynamics_m": s["sinusoid_inverse_dynamics"]["rms_tracking_error_m"],
        "sinusoid_rms_error_pd_m": s["sinusoid_joint_pd"]["rms_tracking_error_m"],
        **laws,
        "hard_block": hard_block_figures(s, results, hard_block),
    }
    return figures, results, runs


def law_figures(summaries: dict, suffix: str) -> dict:
    """One law's figures from the study's summaries (its runs' names end in `suffix` after the
    experiment: "" for the corrected law, "_printed" for the printed one): the sinusoid at 5 N/m,
    the quadrant, and the probing's impulse against K with its line (Fig. 6), and the force the
    arm keeps on the block after the impact, whose mean over a cycle is the intercept's share
    that is not the impact."""
    sinusoid = summaries[f"sinusoid{suffix}" if suffix else "sinusoid_k5"]
    quadrant = summaries[f"quadrant{suffix}"]
    probing = {k: summaries[f"probing{suffix}_k{k:g}"] for k in PROBING_STIFFNESS_N_PER_M}
    impulse = {k: p["impulse_per_cycle_n_s"] for k, p in probing.items()}
    slope, intercept, r2 = linear_fit(list(impulse), list(impulse.values()))
    lowest = min(PROBING_STIFFNESS_N_PER_M)
    return {
        "sinusoid_status": sinusoid["status"],
        "sinusoid_end_time_s": sinusoid["end_time_s"],
        "sinusoid_rms_error_m": sinusoid["rms_tracking_error_m"],
        "quadrant_rms_error_m": quadrant["rms_tracking_error_m"],
        "quadrant_corner_errors_m": quadrant["quadrant_corner_errors_m"],
        "impulse_by_k_n_s": {f"{k:g}": v for k, v in impulse.items()},
        "impulse_stiffness_r2": r2,
        "impulse_slope_n_s_per_n_per_m": slope,
        "impulse_intercept_n_s": intercept,
        "impact_peak_force_by_k_n": {f"{k:g}": p["impact_peak_force_n"] for k, p in probing.items()},
        "force_after_impact_n": probing[lowest]["force_after_impact_n"],
        "force_after_impact_by_k_n": {f"{k:g}": p["force_after_impact_n"] for k, p in probing.items()},
    }


def _save(plt, fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_study(results: dict, scenarios: dict, figures: dict, out_dir: Path) -> list:
    """Figures beside the seed's: Fig. 3 (the sinusoid and the quadrant), Fig. 4 (torque
    components), Fig. 5 (forces at the lowest and highest K and under the stiff controllers) and
    Fig. 6 (impulse against K)."""
    plt = pyplot()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    log = results["sinusoid_k5"].log
    t = log["time_s"]
    target = experiment_target(scenarios["sinusoid_k5"])
    a.plot(t - 2.0, [target(ti)[0][0] for ti in t], "k--", label="desired")
    a.plot(t - 2.0, tip_trajectory(log)[:, 0], label="K = 5 N/m, corrected law")
    printed = results["sinusoid_printed"]
    ended = "" if printed.summary["status"] == "ok" else f" ({printed.summary['status']} at {printed.summary['end_time_s']:.1f} s)"
    a.plot(printed.log["time_s"] - 2.0, tip_trajectory(printed.log)[:, 0], alpha=0.7, label=f"K = 5, printed law{ended}")
    a.set_ylim(0.3, 1.0)
    a.set_xlabel("seed time t (s)")
    a.set_ylabel("tip x (m)")
    a.set_title("(a) x = 0.6 + 0.2 sin(pi t / 4)")
    a.legend(fontsize=8)
    qlog = results["quadrant"].log
    qtarget = experiment_target(scenarios["quadrant"])
    desired = np.array([qtarget(ti)[0] for ti in qlog["time_s"]])
    b.plot(desired[:, 0], desired[:, 2], "k--", label="desired")
    tip = tip_trajectory(qlog)
    b.plot(tip[:, 0], tip[:, 2], label="K = 5 N/m, corrected law")
    tip = tip_trajectory(results["quadrant_printed"].log)
    b.plot(tip[:, 0], tip[:, 2], alpha=0.7, label="K = 5 N/m, printed law")
    b.set_aspect("equal")
    b.set_xlabel("x (m)")
    b.set_ylabel("z (m)")
    b.set_title("(b) quadrant, velocity corners")
    b.legend(fontsize=8)
    paths.append(_save(plt, fig, out_dir / "minimum_impedance_fig3_tracking.png"))

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharex=True)
    parts = log["torque_components_nm"].reshape(len(t), len(COMPONENTS), 3)
    for ax, joint, label in zip(axes, (1, 2), ("(a) joint 2 (shoulder pitch)", "(b) joint 3 (elbow)")):
        for i, name in enumerate(COMPONENTS):
            if name != "dynamics":
                ax.plot(t - 2.0, parts[:, i, joint], label=name)
        ax.set_title(label)
        ax.set_xlabel("seed time t (s)")
        ax.set_ylabel("torque (N m)")
        ax.legend(fontsize=8)
    paths.append(_save(plt, fig, out_dir / "minimum_impedance_fig4_torques.png"))

    fig, ax = plt.subplots(figsize=(7, 4))
    for name, label in (
        ("probing_k5", "minimum impedance, K = 5 N/m"),
        ("probing_printed_k5", "minimum impedance, K = 5 N/m, printed law"),
        ("probing_k125", "minimum impedance, K = 125 N/m (25 times)"),
        ("probing_joint_pd", "joint PD + gravity"),
        ("probing_inverse_dynamics", "InverseDynamicsController"),
    ):
        plog = results[name].log
        ax.plot(plog["time_s"], filtered_force_n(plog), label=label)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("force sensor, 100 Hz (N)")
    ax.set_title("probing a wooden block (Fig. 5)")
    ax.legend(fontsize=8)
    paths.append(_save(plt, fig, out_dir / "minimum_impedance_fig5_forces.png"))

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for key, label, colour in (("law_printed", "printed law", "C0"), ("law_corrected", "corrected law", "C1")):
        law = figures[key]
        k = np.array([float(stiffness) for stiffness in law["impulse_by_k_n_s"]])
        impulse = np.array(list(law["impulse_by_k_n_s"].values()))
        slope, intercept = law["impulse_slope_n_s_per_n_per_m"], law["impulse_intercept_n_s"]
        ax.plot(k, impulse, "o", color=colour, label=f"{label}, per cycle")
        ax.plot([0, k.max()], [intercept, intercept + slope * k.max()], "--", color=colour, label=f"{label}: R^2 = {law['impulse_stiffness_r2']:.3f}, intercept {intercept:.2f} N s")
    ax.set_xlabel("stiffness K (N/m)")
    ax.set_ylabel("impulse (N s)")
    ax.set_title("impulse against stiffness (Fig. 6)")
    ax.legend(fontsize=8)
    paths.append(_save(plt, fig, out_dir / "minimum_impedance_fig6_impulse.png"))
    paths.append(_save(plt, plot_hard_block(plt, results, figures["hard_block"]), out_dir / "minimum_impedance_hard_block.png"))
    return paths

