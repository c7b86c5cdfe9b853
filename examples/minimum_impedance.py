"""Seed 001 (Desai and Howe): minimum impedance control of a WAM-like arm, against the stiff
controllers a Drake user would pick.

Identifies the simulated arm first (Coulomb friction by torque ramps, the ten base parameters
from a sinusoidal excitation), then runs on the identified model: the sinusoid of Fig. 3a at five
stiffnesses (and without the acceleration feed-forward, with the friction feed-forward on the
measured rates, on the noisy model), the quadrant of Fig. 3b, and the probing of a wooden block
(Figs. 5-6) at six stiffnesses spanning 50 times; the sinusoid, the quadrant and the probing
again under the law as the seed prints it (`law: printed`); the sinusoid and the probing under
Drake's InverseDynamicsController (exact model, 20 rad/s) and under joint PD with gravity
compensation. Writes each run under --out and the figures; --json prints the figures as one
JSON object (`law_printed` and `law_corrected` hold each law's). About 30 minutes on a slow
2-core machine; --resume reads back the runs a stopped study wrote whole.
"""

import argparse
import json
import sys
from pathlib import Path

from tactile_drake.core.scoring import json_ready
from tactile_drake.runs.minimum_impedance_study import plot_study, run_study

HERE = Path(__file__).resolve().parent


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("out/minimum_impedance"))
    parser.add_argument("--json", action="store_true", help="print the figures as one JSON object (progress goes to stderr)")
    parser.add_argument("--images", type=Path, default=None, help="where to write the figures (default: --out)")
    parser.add_argument("--resume", action="store_true", help="read back the runs already written whole under --out instead of running them again")
    args = parser.parse_args()

    def say(text):
        print(text, file=sys.stderr if args.json else sys.stdout, flush=True)

    figures, results, scenarios = run_study(HERE / "scenarios", args.out, say, resume=args.resume)
    paths = plot_study(results, scenarios, figures, args.images or args.out)
    figures = json_ready(figures)
    (args.out / "study.json").write_text(json.dumps(figures, indent=2) + "\n")
    if args.json:
        print(json.dumps(figures))
        return
    for key, value in figures.items():
        print(f"{key:52} {value}")
    for path in paths:
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
