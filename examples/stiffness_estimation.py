"""Seed 000 section III-B: the forearm probes five materials; Tables I and II beside the seed's.

For each of sponge, rubber sponge, rubber, wood and aluminium, the stiffness_probe scenario runs
with its post made of that material (k_r calibrated on aluminium first, by the same procedure).
Prints d_theta and d_tau (Table I) and k_i, k_o (Table II) beside the seed's values and the
probe-measured truth, and writes out/stiffness/ with each run's summary and the figures:
torque against angle per material (Fig. 5 a-e), d tau / dt on aluminium (Fig. 5 f) and the
measured against the model gravity torque (Fig. 4).
"""

import argparse
import copy
from pathlib import Path

from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.runs.runner import run
from tactile_drake.tasks.stiffness_probe import plot_stiffness_study
from tactile_drake.world.materials import TABLE_II_STIFFNESS_N_PER_M

HERE = Path(__file__).resolve().parent
MATERIALS = ("sponge", "rubber_sponge", "rubber", "wood", "aluminium")
# Seed 000 Table I (d_theta 1e-4 rad, d_tau 1e-2 Nm) and Table II (k_i, k_o in N/m).
SEED = {
    "sponge": (39.53, 2.98, 260.84),
    "rubber_sponge": (10.82, 3.0, 959.3),
    "rubber": (4.12, 2.79, 2343.78),
    "wood": (3.84, 2.92, 2469.04),
    "aluminium": (2.758, 2.93, 3468.6),
}


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenario", default=HERE / "scenarios" / "stiffness_probe_wood.yaml")
    parser.add_argument("--out", default="out/stiffness")
    args = parser.parse_args()
    base = load_scenario(args.scenario)
    out = Path(args.out)
    results = {}
    for material in MATERIALS:
        scenario = copy.deepcopy(base)
        for obj in scenario.objects:
            obj.material = material
        print(f"probing {material} ...")
        results[material] = run(scenario, out / material, progress=False)
    print()
    print(f"{'':14} {'d_theta [1e-4 rad]':>20} {'d_tau [1e-2 Nm]':>17} {'k_i [N/m]':>17} {'k_o [N/m]':>24} {'class':>20}")
    print(f"{'material':14} {'ours':>9} {'seed':>10} {'ours':>8} {'seed':>8} {'ours':>8} {'seed':>8} {'ours':>8} {'truth':>7} {'err':>6} {'seed':>8} {'ours/truth':>20}")
    for material, result in results.items():
        s = result.summary
        d_theta, d_tau, k_i_seed = SEED[material]
        k_o, k_true = s["stiffness_estimate_n_per_m"], s["stiffness_true_n_per_m"]
        bound = bool(s.get("stiffness_lower_bound"))
        # A lower bound (an object too stiff for the sensors and the arm model to resolve) has no error.
        error = f"{100 * (k_o - k_true) / k_true:+5.1f}%" if k_o and k_true and not bound else "   -  "
        k_o_text = f">{k_o:7.0f}" if bound else f"{k_o:8.0f}"
        print(
            f"{material:14} {1e4 * (s['delta_theta_rad'] or 0):9.2f} {d_theta:10.2f} {1e2 * (s['delta_tau_nm'] or 0):8.2f} {d_tau:8.2f} "
            f"{s['total_stiffness_n_per_m'] or 0:8.1f} {k_i_seed:8.1f} {k_o_text} {k_true or 0:7.0f} {error} "
            f"{TABLE_II_STIFFNESS_N_PER_M.get(material, float('inf')):8.0f} {s['classification']!s:>9}/{s['classification_true']!s:<10}"
        )
    print("\ncontact point error (torque ratio): " + ", ".join(f"{m} {1000 * r.summary['contact_point_error_m']:.1f} mm" for m, r in results.items()))
    print("contact flagged (gravity observer) after the first true touch, at the true force:")
    for material, result in results.items():
        s = result.summary
        delay = s["first_contact_time_s"] - s["first_contact_time_true_s"]
        print(f"  {material:14} {1000 * delay:6.0f} ms  {s['contact_force_at_detection_n']:.2f} N")
    figure = plot_stiffness_study({m: r.log for m, r in results.items()}, {m: r.summary for m, r in results.items()}, out)
    print(f"wrote {figure}")


if __name__ == "__main__":
    main()
