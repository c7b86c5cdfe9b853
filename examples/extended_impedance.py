"""Seed 002's simulation: the planar 3-link arm's tip follows a circle across a stiff wall under the
inertially decoupled impedance controller (IDIC, W = H), against the coupled alternatives.

Runs the shipped scenario (IDIC) and the same with: the general law with W = I (full Lambda_E,
inertially coupled); a plain operational-space impedance controller without null-space control;
the plant step halved; and (with --hydroelastic) the hydroelastic wall. Then the planar 4-link
arm (two degrees of redundancy) on the same task, under the IDIC and under W = I. Then the studies
(`tactile_drake/runs/extended_impedance_study.py`, unless --skip-studies): kappa over its stable
range, alpha against the paper's alpha < 1, and the controller's link masses off by 10 %.
Writes out/extended_impedance/<case>/{summary.json, log.npz, extended_impedance.png},
comparison.json, the comparison figure and the studies' figure; with --images, also the README's
figures under examples/images/. About 17 minutes with the studies, 5 without.

    python examples/extended_impedance.py [--json] [--meshcat] [--hydroelastic] [--images] [--skip-studies] [--resume]

--json prints only the task's figures as one JSON object.
"""

import argparse
import dataclasses
import json
import shutil
import sys
from pathlib import Path

from tactile_drake.control.extended_impedance_law import DIAGNOSTICS
from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.core.scoring import json_ready
from tactile_drake.runs.extended_impedance_study import plot_studies, study_cases, study_figures
from tactile_drake.runs.runner import read_run, run
from tactile_drake.world.truth import TRUTH

HERE = Path(__file__).resolve().parent
SCENARIO = HERE / "scenarios" / "extended_impedance_wall.yaml"
SCENARIO_4LINK = HERE / "scenarios" / "extended_impedance_wall_4link.yaml"
JSON_KEYS = (
    "free_rms_error_m",
    "steady_force_n",
    "steady_force_true_n",
    "peak_force_n",
    "null_velocity_error_jump",
    "null_velocity_error_jump_w_identity",
    "free_rms_error_w_identity_m",
    "step_halving_force_change_rel",
    "lambda_e_offdiagonal_rel",
    "lambda_e_offdiagonal_rel_from_plant",
    "arm_4link",
)
# The studies' figures (present unless --skip-studies).
STUDY_JSON_KEYS = ("kappa_stable_range", "kappa_first_unstable", "alpha_study", "alpha_stable_max", "model_error_null_jump_rad_per_s", "exact_model_null_jump_rad_per_s", "chosen_inertia_study")


def with_spec(scenario, **changes):
    return dataclasses.replace(scenario, spec=dataclasses.replace(scenario.spec, **changes))


def cases(scenario, hydroelastic: bool) -> dict:
    """name -> scenario of every run."""
    found = {
        "idic": scenario,
        "w_identity": with_spec(scenario, controller="general", weighting="identity"),
        "operational_space": with_spec(scenario, controller="operational_space"),
        "idic_half_step": scenario.with_plant_config(time_step=scenario.plant_config.time_step / 2),
        "idic_1khz": with_spec(scenario, control_period_s=0.001),
    }
    if hydroelastic:
        found["idic_hydroelastic"] = scenario.with_plant_config(contact_model="hydroelastic_with_fallback")
    four = load_scenario(SCENARIO_4LINK)
    found["arm_4link"] = four
    found["arm_4link_w_identity"] = with_spec(four, controller="general", weighting="identity")
    return found


def four_link_figures(results: dict) -> dict:
    """The 4-link arm's figures (r = 2) beside the 3-link's criteria: its IDIC run's free RMS
    error, dwell force against its law, Lambda_E's coupling from the plant's own mass matrix and
    the null motion's jump at the impact; and the same under W = I."""
    def figures_of(summary):
        law = summary["steady_force_formula_n"]
        return {
            "status": summary["status"],
            "free_rms_error_m": summary["free_rms_error_m"],
            "dwell_force_n": summary["steady_force_n"],
            "dwell_force_law_n": law,
            "dwell_force_error_rel": (summary["steady_force_n"] - law) / law,
            "peak_force_n": summary["peak_force_n"],
            "lambda_e_offdiagonal_rel_from_plant": summary["lambda_e_offdiagonal_rel_from_plant"],
            "null_velocity_error_jump": summary["null_velocity_error_jump"],
            "manipulability_min_m2": summary["manipulability_min_m2"],
        }

    figures = figures_of(results["arm_4link"].summary)
    figures["w_identity"] = figures_of(results["arm_4link_w_identity"].summary)
    return figures


def comparison_figure(results: dict, path: Path) -> Path:
    """Around the impact: the null velocity error (each law's own unit-V coordinates), the
    normal force (truth) and the manipulability, for the IDIC, W = I and the plain
    operational-space controller."""
    from tactile_drake.base.plotting import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    t_c = results["idic"].summary["first_contact_time_true_s"]
    labels = {"idic": "IDIC (W = H)", "w_identity": "general law, W = I", "operational_space": "operational space, no null control (e_N off scale)"}
    for name, label in labels.items():
        log = results[name].log
        t = log["time_s"]
        window = (t > t_c - 0.15) & (t < t_c + 0.35)
        diag = log["diagnostics"]
        axes[0].plot(t[window], diag[window, DIAGNOSTICS["null_velocity_error_rad_per_s"]], label=label)
        axes[1].plot(t[window], log["contact_truth"][window, TRUTH["force_n"]], label=label)
        axes[2].plot(t[window], diag[window, DIAGNOSTICS["manipulability_m2"]], label=label)
    for ax in axes:
        ax.axvline(t_c, color="k", lw=0.6, ls=":")
    axes[0].set_ylabel("e_N' = x_Nd' - x_N' [rad/s]")
    axes[0].set_ylim(-2.0, 2.0)
    axes[0].legend(fontsize=8)
    axes[0].set_title("impact at the wall (dotted: first contact)")
    axes[1].set_ylabel("normal force (truth) [N]")
    axes[2].set_ylabel("manipulability [m^2]")
    axes[2].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--json", action="store_true", help="print the task's figures as one JSON object")
    parser.add_argument("--meshcat", action="store_true", help="show the IDIC run live in Meshcat (the URL is printed)")
    parser.add_argument("--hydroelastic", action="store_true", help="also run the hydroelastic wall")
    parser.add_argument("--images", action="store_true", help="copy the figures to examples/images/")
    parser.add_argument("--skip-studies", action="store_true", help="run the comparison only, not the kappa, alpha and model-error studies")
    parser.add_argument("--resume", action="store_true", help="read back the runs already written whole under --out instead of running them again")
    parser.add_argument("--out", default="out/extended_impedance")
    args = parser.parse_args(argv)
    say = (lambda message: print(message, file=sys.stderr)) if args.json else print
    out = Path(args.out)
    scenario = load_scenario(SCENARIO)
    meshcat = None
    if args.meshcat:
        from pydrake.geometry import Meshcat, MeshcatParams

        meshcat = Meshcat(MeshcatParams(host="localhost"))
        say(f"Meshcat is live at {meshcat.web_url()}")
    results = {}
    runs = cases(scenario, args.hydroelastic)
    if not args.skip_studies:
        runs.update(study_cases(scenario))
    for i, (name, case) in enumerate(runs.items()):
        done = read_run(out / name) if args.resume else None
        say(f"[{i + 1}/{len(runs)}] {name} {'(read back)' if done else '...'}")
        results[name] = done or run(case, out / name, meshcat=meshcat if name == "idic" else None, progress=False, plots=name in ("idic", "w_identity", "operational_space", "arm_4link"))
    return report(results, out, args.images, args.json, None if args.skip_studies else scenario)


def report(results: dict, out: Path, images: bool, as_json: bool, studied=None) -> int:
    """The task's figures, comparison.json, the comparison figure and (with `images`) the
    README's figures, from the runs' results (each with .summary and .log); with `studied` (the
    shipped scenario), the studies' figures and figure too."""
    h, i = results["idic"].summary, results["w_identity"].summary
    figures = {
        "free_rms_error_m": h["free_rms_error_m"],
        "steady_force_n": h["steady_force_n"],
        "steady_force_true_n": h["steady_force_true_n"],
        "peak_force_n": h["peak_force_n"],
        "null_velocity_error_jump": h["null_velocity_error_jump"],
        "null_velocity_error_jump_w_identity": i["null_velocity_error_jump"],
        "free_rms_error_w_identity_m": i["free_rms_error_m"],
        "step_halving_force_change_rel": abs(results["idic_half_step"].summary["steady_force_n"] - h["steady_force_n"]) / h["steady_force_n"],
        "lambda_e_offdiagonal_rel": h["lambda_e_offdiagonal_rel"],
        "lambda_e_offdiagonal_rel_from_plant": h["lambda_e_offdiagonal_rel_from_plant"],
        "arm_4link": four_link_figures(results),
    }
    keys = ("free_rms_error_m", "free_max_error_m", "steady_force_n", "steady_force_true_n", "steady_force_formula_n", "steady_penetration_m", "peak_force_n", "null_velocity_error_jump", "null_velocity_error_jump_coupling_prediction", "null_velocity_error_drift_before", "null_velocity_error_jump_inertia_coordinates", "null_velocity_error_jump_identity_coordinates", "manipulability_range_impact_m2", "lambda_e_offdiagonal_rel", "lambda_e_offdiagonal_rel_from_plant", "peak_torque_nm", "real_time_factor")
    comparison = {name: json_ready({k: r.summary.get(k) for k in keys}) for name, r in results.items()}
    comparison["figures"] = json_ready(figures)
    comparison["jump_ratio_w_identity_over_w_h"] = round(i["null_velocity_error_jump"] / h["null_velocity_error_jump"], 3)
    comparison["jump_ratio_250hz_over_1khz"] = round(h["null_velocity_error_jump"] / results["idic_1khz"].summary["null_velocity_error_jump"], 3)
    if "idic_hydroelastic" in results:
        comparison["hydroelastic_steady_force_change_rel"] = round((results["idic_hydroelastic"].summary["steady_force_n"] - h["steady_force_n"]) / h["steady_force_n"], 6)
    (out / "comparison.json").write_text(json.dumps(comparison, indent=2) + "\n")
    figure = comparison_figure(results, out / "extended_impedance_compare.png")
    json_keys = JSON_KEYS
    if studied is not None:
        studies = study_figures(results, studied)
        figures.update(studies)
        json_keys += STUDY_JSON_KEYS
        (out / "studies.json").write_text(json.dumps(json_ready(studies), indent=2) + "\n")
        studies_figure = plot_studies(studies, out / "extended_impedance_studies.png")
    if images:
        images = HERE / "images"
        shutil.copy(out / "idic" / "extended_impedance.png", images / "extended_impedance_idic.png")
        shutil.copy(out / "w_identity" / "extended_impedance.png", images / "extended_impedance_w_identity.png")
        shutil.copy(figure, images / "extended_impedance_compare.png")
        shutil.copy(out / "arm_4link" / "extended_impedance.png", images / "extended_impedance_4link.png")
        if studied is not None:
            shutil.copy(studies_figure, images / "extended_impedance_studies.png")
    if as_json:
        print(json.dumps(json_ready({k: figures[k] for k in json_keys})))
        return 0
    print(json.dumps(json_ready(figures), indent=2))
    print(f"W = I jump / W = H jump: {comparison['jump_ratio_w_identity_over_w_h']:.1f}; W = H jump at 250 Hz / at 1 kHz: {comparison['jump_ratio_250hz_over_1khz']:.2f}")
    print(f"wrote {out}/comparison.json, {figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
