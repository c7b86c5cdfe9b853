"""Obstacle avoidance through tactile interaction (seed 000 section IV): the arm reaches for a
target, meets an unknown obstacle with its forearm, measures how stiff it is, softens, follows
its outline at a constant force and reaches the target, coming away with the obstacle's shape.

Runs examples/scenarios/avoid_cylinder.yaml unless another scenario is given; writes
out/avoidance/<scenario>/{summary.json, log.npz, contour.png, force.png, avoidance.html}. With
--meshcat the run is also shown live (the URL is printed).
"""

import argparse
from pathlib import Path

from pydrake.geometry import Meshcat, MeshcatParams

from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.runs.runner import run

HERE = Path(__file__).resolve().parent
# How the vertex was found (summary.json's vertex_method).
VERTEX_METHODS = {"touch_lines": ", where the forearm's lines at the first touch and at the release meet", "cluster": ", the mean of the pivot points"}


def _mm(value):
    return "-" if value is None else f"{1e3 * value:.1f} mm"


def main(default_scenario: str = "avoid_cylinder.yaml", description: str = __doc__):
    """Runs the scenario given on the command line, else `default_scenario` (in scenarios/)."""
    parser = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scenario", nargs="?", default=HERE / "scenarios" / default_scenario)
    parser.add_argument("--out", help="output directory (default out/avoidance/<scenario name>)")
    parser.add_argument("--meshcat", action="store_true", help="print the live Meshcat URL")
    args = parser.parse_args()
    scenario_path = Path(args.scenario)
    out = Path(args.out or Path("out/avoidance") / scenario_path.stem)
    meshcat = Meshcat(MeshcatParams(host="localhost"))
    if args.meshcat:
        print(f"Meshcat is live at {meshcat.web_url()}")
    result = run(load_scenario(scenario_path), out, meshcat=meshcat, html_path=out / "avoidance.html")
    s = result.summary
    k, k_true = s["stiffness_estimate_n_per_m"], s["stiffness_true_n_per_m"]
    print(f"status {s['status']}; stages: {' -> '.join(s['stages_reached'])}; ended at {s['end_time_s']:.1f} s of at most {s['duration_s']:.0f}")
    if k is None:
        print("object stiffness not measured (the elbow never probed it)")
    else:
        print(
            f"object stiffness {round(k)} N/m (truth {k_true if k_true is None else round(k_true)} N/m), "
            f"class {s['classification']} (truth {s['classification_true']})"
        )
    mean = s["mean_contact_force_n"]
    print(
        f"contact force while following: mean {mean if mean is None else round(mean, 2)} N for a set "
        f"{s['contact_force_setpoint_n']} N, max {s['max_contact_force_n']:.2f} N"
    )
    print(
        f"{len(s['contact_points_estimated_m'])} contact points; B-spline contour within "
        f"{_mm(s['contour_error_max_m'])} of the surface (rms {_mm(s['contour_error_rms_m'])})"
        + (f"; vertex found within {_mm(s.get('vertex_error_m'))}{VERTEX_METHODS.get(s.get('vertex_method'), '')}" if "vertex_estimated_m" in s else "")
    )
    if s.get("contour_pivot_time_s"):
        start, end = s["contour_pivot_time_s"]
        print(f"from {start:.1f} to {end:.1f} s the forearm pivoted over the vertex (its points traced no arc between the touch lines): the contour there is the vertex")
    if s.get("target_blocked_by"):
        print(f"target blocked: the first contact was on the {s['target_blocked_by'].replace('_', ' ')}, which has no way round")
    print(f"target reached: {s['target_reached']} (tip {_mm(s['final_position_error_m'])} from it)")
    print(f"wrote {out}/summary.json, log.npz, contour.png, force.png, avoidance.html")


if __name__ == "__main__":
    main()
