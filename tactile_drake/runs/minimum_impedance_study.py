"""Seed 001's experiments on the simulated WAM, and the comparison with the stiff controllers a
Drake user would pick: every run of `examples/minimum_impedance.py`, its JSON figures and the
figures to lay beside the seed's Figs. 3-6."""

import copy
from pathlib import Path

import numpy as np

from tactile_drake.base.plotting import pyplot
from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.identification.wam_experiments import identify
from tactile_drake.runs.runner import run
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


def _variant(base, **changes):
    scenario = copy.deepcopy(base)
    for key, value in changes.items():
        setattr(scenario.spec, key, value)
    return scenario


def run_study(scenarios_dir: Path, out_dir: Path, say=print) -> tuple:
    """Every run of the study; returns (the JSON figures, {name: RunResult}, {name: Scenario})."""
    sinusoid = load_scenario(scenarios_dir / "wam_sinusoid.yaml")
    quadrant = load_scenario(scenarios_dir / "wam_quadrant.yaml")
    probing = load_scenario(scenarios_dir / "wam_probing.yaml")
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
        probing_inverse_dynamics=_variant(probing, controller="inverse_dynamics"),
        probing_joint_pd=_variant(probing, controller="joint_pd"),
    )
    runs.update({f"probing_k{k:g}": _variant(probing, stiffness_n_per_m=k) for k in PROBING_STIFFNESS_N_PER_M})
    results = {}
    for i, (name, scenario) in enumerate(runs.items()):
        say(f"[{i + 1}/{len(runs)}] {name} ...")
        results[name] = run(scenario, out_dir / name, progress=False, plots=False)
    s = {name: r.summary for name, r in results.items()}
    impulse = {k: s[f"probing_k{k:g}"]["impulse_per_cycle_n_s"] for k in PROBING_STIFFNESS_N_PER_M}
    _, intercept, r2 = linear_fit(list(impulse), list(impulse.values()))
    low = [k for k in PROBING_STIFFNESS_N_PER_M if k <= 125.0]
    r2_low = linear_fit(low, [impulse[k] for k in low])[2]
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
        "sinusoid_rms_error_m": base["rms_tracking_error_m"],
        "sinusoid_rms_error_noisy_model_m": s["sinusoid_noisy_model"]["rms_tracking_error_m"],
        "sinusoid_rms_error_no_acceleration_feedforward_m": s["sinusoid_no_acceleration_feedforward"]["rms_tracking_error_m"],
        "sinusoid_rms_error_friction_on_measured_m": s["sinusoid_friction_on_measured"]["rms_tracking_error_m"],
        "sinusoid_rms_error_by_k": {f"{k:g}": s[f"sinusoid_k{k:g}"]["rms_tracking_error_m"] for k in SWEEP_STIFFNESS_N_PER_M},
        "quadrant_rms_error_m": s["quadrant"]["rms_tracking_error_m"],
        "quadrant_corner_errors_m": s["quadrant"]["quadrant_corner_errors_m"],
        "torque_rms_nm": {name: base["torque_rms_nm"][name] for name in ("gravity", "friction", "pd")},
        "impact_peak_force_by_k_n": {f"{k:g}": s[f"probing_k{k:g}"]["impact_peak_force_n"] for k in PROBING_STIFFNESS_N_PER_M},
        "force_after_impact_by_k_n": {f"{k:g}": s[f"probing_k{k:g}"]["force_after_impact_n"] for k in PROBING_STIFFNESS_N_PER_M},
        "impulse_by_k_n_s": {f"{k:g}": v for k, v in impulse.items()},
        "impulse_stiffness_r2": r2,
        "impulse_stiffness_r2_up_to_125_n_per_m": r2_low,
        "impulse_intercept_n_s": intercept,
        "impulse_inverse_dynamics_n_s": s["probing_inverse_dynamics"]["impulse_per_cycle_n_s"],
        "impulse_pd_n_s": s["probing_joint_pd"]["impulse_per_cycle_n_s"],
        "impulse_ratio_vs_inverse_dynamics": s["probing_inverse_dynamics"]["impulse_per_cycle_n_s"] / ours,
        "impulse_ratio_vs_pd": s["probing_joint_pd"]["impulse_per_cycle_n_s"] / ours,
        "impact_peak_inverse_dynamics_n": s["probing_inverse_dynamics"]["impact_peak_force_n"],
        "impact_peak_pd_n": s["probing_joint_pd"]["impact_peak_force_n"],
        "sinusoid_rms_error_inverse_dynamics_m": s["sinusoid_inverse_dynamics"]["rms_tracking_error_m"],
        "sinusoid_rms_error_pd_m": s["sinusoid_joint_pd"]["rms_tracking_error_m"],
    }
    return figures, results, runs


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
    a.plot(t - 2.0, tip_trajectory(log)[:, 0], label="K = 5 N/m")
    a.plot(t - 2.0, tip_trajectory(results["sinusoid_no_acceleration_feedforward"].log)[:, 0], alpha=0.7, label="K = 5, no acceleration feed-forward")
    a.set_xlabel("seed time t (s)")
    a.set_ylabel("tip x (m)")
    a.set_title("(a) x = 0.6 + 0.2 sin(pi t / 4)")
    a.legend(fontsize=8)
    qlog = results["quadrant"].log
    qtarget = experiment_target(scenarios["quadrant"])
    desired = np.array([qtarget(ti)[0] for ti in qlog["time_s"]])
    b.plot(desired[:, 0], desired[:, 2], "k--", label="desired")
    tip = tip_trajectory(qlog)
    b.plot(tip[:, 0], tip[:, 2], label="K = 5 N/m")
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
    for name, label in (("probing_k5", "minimum impedance, K = 5 N/m"), ("probing_k125", "minimum impedance, K = 125 N/m (25 times)"), ("probing_joint_pd", "joint PD + gravity"), ("probing_inverse_dynamics", "InverseDynamicsController")):
        plog = results[name].log
        ax.plot(plog["time_s"], filtered_force_n(plog), label=label)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("contact force, 100 Hz (N)")
    ax.set_title("probing a wooden block (Fig. 5)")
    ax.legend(fontsize=8)
    paths.append(_save(plt, fig, out_dir / "minimum_impedance_fig5_forces.png"))

    fig, ax = plt.subplots(figsize=(6, 4))
    k = np.array([float(key) for key in figures["impulse_by_k_n_s"]])
    impulse = np.array(list(figures["impulse_by_k_n_s"].values()))
    slope, intercept, r2 = linear_fit(k, impulse)
    ax.plot(k, impulse, "o", label="per cycle")
    ax.plot([0, k.max()], [intercept, intercept + slope * k.max()], "--", label=f"fit, R^2 = {r2:.3f}, intercept {intercept:.2f} N s")
    ax.set_xlabel("stiffness K (N/m)")
    ax.set_ylabel("impulse (N s)")
    ax.set_title("impulse against stiffness (Fig. 6)")
    ax.legend(fontsize=8)
    paths.append(_save(plt, fig, out_dir / "minimum_impedance_fig6_impulse.png"))
    return paths

