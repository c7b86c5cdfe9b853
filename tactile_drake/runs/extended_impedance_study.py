"""The studies that seed 002's claims need, run on its wall scenario by
`examples/extended_impedance.py`: kappa (the null motion's gain) over its stable range at the
controller's 250 Hz, the force scaling alpha against the paper's condition alpha < 1, a
controller model whose link masses are off by 10 %, and eq. 22's chosen tip inertia m_d against
eq. 23's (the arm's own), with what each does to the contact force, to stability and to the
null motion's jump at the impact."""

import dataclasses

import numpy as np

from tactile_drake.world.truth import TRUTH

# kappa, x_Nd' = kappa Lambda_N^-1 V^T grad m (the seed's 100), doubling up to divergence.
KAPPAS = (25.0, 50.0, 100.0, 200.0, 400.0, 800.0, 1600.0, 3200.0)
# alpha (the seed's 0.8): its condition alpha < 1 and beyond.
ALPHAS = (0.5, 0.8, 1.0, 1.2, 1.5, 2.0, 3.0, 5.0)
# The controller's link masses off by 10 %, base to tip, with alternating signs: the same
# fraction on every link scales H as a whole, which leaves the null space W = H weights.
MASS_ERRORS = {"heavier_base": [0.1, -0.1, 0.1], "lighter_base": [-0.1, 0.1, -0.1]}
# Eq. 22's desired tip inertia m_d, kg, under the general law (W = H): lighter and heavier than
# the tip's own inertia over the run (Lambda's eigenvalues 2.9-3.0 and 9.3-12.3 kg).
TIP_MASSES_KG = (1.0, 3.0, 10.0)
# Stable contact: the run ends whole, and over the dwell the force's mean keeps within this of
# its law and its standard deviation within this of the law (a chattering contact can average
# to its law: at alpha = 1.2 the mean is 0.6 % off, the deviation 36 N).
DWELL_FORCE_TOLERANCE = 0.03


def _with_spec(scenario, **changes):
    return dataclasses.replace(scenario, spec=dataclasses.replace(scenario.spec, **changes))


def study_cases(scenario) -> dict:
    """name -> scenario of every study run but the shipped scenario's own (kappa and alpha at
    their seed values are the "idic" case)."""
    spec = scenario.spec
    cases = {f"kappa_{k:g}": _with_spec(scenario, kappa=k) for k in KAPPAS if k != spec.kappa}
    cases.update({f"alpha_{a:g}": _with_spec(scenario, alpha=a) for a in ALPHAS if a != spec.alpha})
    cases.update({f"mass_error_{name}": _with_spec(scenario, model_mass_error=error) for name, error in MASS_ERRORS.items()})
    cases.update({f"tip_mass_{m:g}": _with_spec(scenario, controller="general", desired_tip_mass_kg=m) for m in TIP_MASSES_KG})
    return cases


def dwell_force_spread_n(run, dwell_s: float) -> float:
    """The true normal force's standard deviation over the run's last `dwell_s`: 0 for a steady
    contact, large where it chatters or bounces."""
    t, force = run.log["time_s"], run.log["contact_truth"][:, TRUTH["force_n"]]
    return float(np.std(force[t >= t[-1] - dwell_s]))


def _contact_figures(run, dwell_s: float) -> dict:
    s = run.summary
    ok = s["status"] == "ok"
    law = s["steady_force_formula_n"]
    error = (s["steady_force_n"] - law) / law if ok and law else None
    spread = dwell_force_spread_n(run, dwell_s) if ok else None
    return {
        "status": s["status"],
        "end_time_s": s["end_time_s"],
        "stable": bool(ok and error is not None and abs(error) <= DWELL_FORCE_TOLERANCE and spread <= DWELL_FORCE_TOLERANCE * law),
        "free_rms_error_m": s["free_rms_error_m"],
        "dwell_force_n": s["steady_force_n"] if ok else None,
        "dwell_force_law_n": law,
        "dwell_force_error_rel": error,
        "dwell_force_spread_n": spread,
        "peak_force_n": s["peak_force_n"],
        "null_velocity_error_jump_rad_per_s": s["null_velocity_error_jump"],
        "null_velocity_error_max_rad_per_s": s["null_velocity_error_max_rad_per_s"],
    }


def stable_range(values, is_stable, seed):
    """[lowest, highest] of the unbroken run of stable `values` (ascending) that holds `seed`;
    None where the seed's own is not stable or not among them."""
    if seed not in values or not is_stable(seed):
        return None
    low = high = values.index(seed)
    while low > 0 and is_stable(values[low - 1]):
        low -= 1
    while high < len(values) - 1 and is_stable(values[high + 1]):
        high += 1
    return [values[low], values[high]]


def study_figures(results: dict, scenario) -> dict:
    """The studies' figures from the runs (`results`: name -> run with .summary and .log, the
    shipped scenario's as "idic"): per kappa and per alpha the contact's figures, kappa's stable
    range (`stable_range` about the seed's), the largest stable alpha, and the null jump under
    each model error against the exact model's."""
    spec, dwell = scenario.spec, scenario.spec.dwell_average_s
    run_of = lambda key, value, seed: results["idic"] if value == seed else results[f"{key}_{value:g}"]
    kappa = {f"{k:g}": _contact_figures(run_of("kappa", k, spec.kappa), dwell) for k in KAPPAS}
    alpha = {f"{a:g}": _contact_figures(run_of("alpha", a, spec.alpha), dwell) for a in ALPHAS}
    exact = results["idic"].summary
    model_error = {
        name: {
            "model_mass_error": error,
            "null_velocity_error_jump_rad_per_s": results[f"mass_error_{name}"].summary["null_velocity_error_jump"],
            "lambda_e_offdiagonal_rel_from_plant": results[f"mass_error_{name}"].summary["lambda_e_offdiagonal_rel_from_plant"],
            "free_rms_error_m": results[f"mass_error_{name}"].summary["free_rms_error_m"],
            "dwell_force_n": results[f"mass_error_{name}"].summary["steady_force_n"],
        }
        for name, error in MASS_ERRORS.items()
    }
    return {
        "kappa_study": kappa,
        "kappa_stable_range": stable_range(KAPPAS, lambda k: kappa[f"{k:g}"]["stable"], spec.kappa),
        "kappa_first_unstable": next((k for k in KAPPAS if k > spec.kappa and not kappa[f"{k:g}"]["stable"]), None),
        "alpha_study": alpha,
        "alpha_stable_max": max((a for a in ALPHAS if alpha[f"{a:g}"]["stable"]), default=None),
        "model_error_study": model_error,
        "model_error_null_jump_rad_per_s": max(m["null_velocity_error_jump_rad_per_s"] for m in model_error.values()),
        "exact_model_null_jump_rad_per_s": exact["null_velocity_error_jump"],
        # Eq. 22 with M_Ed = diag(m_d I, Lambda_N), and (key "arm") eq. 23's M_Ed = Lambda_E.
        "chosen_inertia_study": {"arm": _contact_figures(results["idic"], dwell), **{f"{m:g}": _contact_figures(results[f"tip_mass_{m:g}"], dwell) for m in TIP_MASSES_KG}},
    }


def plot_studies(figures: dict, path):
    """One figure of the three studies: the null motion's jump at the impact against kappa (the
    diverged ones marked), the dwell force against its law and its spread against alpha (the
    paper's alpha < 1 shaded), the jump under each model error, and the peak force and the
    dwell's spread under eq. 22's chosen tip inertia against eq. 23's."""
    from tactile_drake.base.plotting import pyplot, save_figure

    plt = pyplot()
    fig, (a, b, c, d) = plt.subplots(1, 4, figsize=(20, 4))
    kappa = figures["kappa_study"]
    values = [float(k) for k in kappa]
    whole = [float(k) for k, f in kappa.items() if f["status"] == "ok"]
    a.semilogx(whole, [kappa[f"{k:g}"]["null_velocity_error_jump_rad_per_s"] for k in whole], "o-", label="jump at the impact")
    a.semilogx(whole, [kappa[f"{k:g}"]["null_velocity_error_max_rad_per_s"] for k in whole], "s--", label="largest |e_N'| over the run")
    for k in values:
        if kappa[f"{k:g}"]["status"] != "ok":
            a.axvline(k, color="C3", ls=":", label=f"kappa = {k:g}: {kappa[f'{k:g}']['status']} at {kappa[f'{k:g}']['end_time_s']:.2f} s")
    a.set_xlabel("kappa")
    a.set_ylabel("null velocity error [rad/s]")
    a.set_title("(a) kappa at 250 Hz (the seed's 100)")
    a.legend(fontsize=7)
    alpha = figures["alpha_study"]
    alphas = [float(x) for x in alpha]
    b.plot(alphas, [alpha[f"{x:g}"]["dwell_force_n"] for x in alphas], "o-", label="dwell force (truth mean)")
    b.plot(alphas, [alpha[f"{x:g}"]["dwell_force_law_n"] for x in alphas], "k--", label="its law (static)")
    b.plot(alphas, [alpha[f"{x:g}"]["dwell_force_spread_n"] for x in alphas], "^-", label="dwell force's s.d.")
    b.axvspan(min(alphas), 1.0, color="0.9", label="the paper's alpha < 1")
    b.set_xlabel("alpha")
    b.set_ylabel("force [N]")
    b.set_title("(b) force scaling alpha (the seed's 0.8)")
    b.legend(fontsize=7)
    errors = figures["model_error_study"]
    names = ["exact model", *[f"{name}\n{errors[name]['model_mass_error']}" for name in errors]]
    jumps = [figures["exact_model_null_jump_rad_per_s"], *[e["null_velocity_error_jump_rad_per_s"] for e in errors.values()]]
    c.bar(names, jumps, color=["C0", "C1", "C2"])
    c.set_ylabel("null velocity error's jump at the impact [rad/s]")
    c.set_title("(c) the controller's link masses off by 10 %")
    chosen = figures["chosen_inertia_study"]
    labels = ["eq. 23\n(M_Ed = Lambda_E)", *[f"m_d = {m} kg" for m in chosen if m != "arm"]]
    x = np.arange(len(chosen))
    d.bar(x - 0.2, [f["peak_force_n"] for f in chosen.values()], 0.4, label="peak force at the impact")
    d.bar(x + 0.2, [f["dwell_force_spread_n"] for f in chosen.values()], 0.4, label="dwell force's s.d.")
    d.set_xticks(x, labels)
    d.set_yscale("log")
    d.set_ylabel("force [N]")
    d.set_title("(d) eq. 22: a chosen tip inertia m_d")
    d.legend(fontsize=7)
    return save_figure(fig, path)
