"""The forearm presses into a sponge and holds 3 N: watch the torque sensors work.

Writes out/press/{summary.json, log.npz, press.png, press.html}. With --meshcat the run is also
shown live (the URL is printed). Another scenario can be given as the first argument.
"""

import argparse
from pathlib import Path

from pydrake.geometry import Meshcat, MeshcatParams

from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.runs.runner import run

HERE = Path(__file__).resolve().parent


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("scenario", nargs="?", default=HERE / "scenarios" / "press_sponge.yaml")
    parser.add_argument("--out", default="out/press")
    parser.add_argument("--meshcat", action="store_true", help="print the live Meshcat URL")
    args = parser.parse_args()
    meshcat = Meshcat(MeshcatParams(host="localhost"))
    if args.meshcat:
        print(f"Meshcat is live at {meshcat.web_url()}")
    out = Path(args.out)
    result = run(load_scenario(args.scenario), out, meshcat=meshcat, html_path=out / "press.html")
    s = result.summary
    print(
        f"contact detected at {s['first_contact_time_s']} s (true first contact "
        f"{s['first_contact_time_true_s']} s) on the {s['contact_link']}; held "
        f"{s['mean_contact_force_n']:.2f} N for a set {s['contact_force_setpoint_n']} N; object "
        f"stiffness (probe) {s['stiffness_true_n_per_m']:.0f} N/m, {s['classification_true']}"
    )
    print(f"wrote {out}/summary.json, log.npz, press.png, press.html")


if __name__ == "__main__":
    main()
