"""k_r calibrated on aluminium by the same procedure (seed 000 III-B): a stiffness probe of the
same pose and object shape, made of aluminium (k_o ~ infinity), measures the arm's own stiffness."""

import copy

from tactile_drake.scenario import Scenario

_CACHE: dict = {}


def arm_stiffness_scale(scenario: Scenario) -> float:
    """The k_r scale for `scenario`'s pose and objects: k_i measured on aluminium over the arm
    model's k_r (on aluminium k_i = k_r). Cached per pose and geometry within the process."""
    from tactile_drake.probe_diagram import build_stiffness_probe
    from tactile_drake.runner import collect_log, simulate
    from tactile_drake.systems.contact_estimator import ESTIMATE

    aluminium = copy.deepcopy(scenario)
    for obj in aluminium.objects:
        obj.material = "aluminium"
    aluminium.probe.arm_stiffness_scale = 1.0
    key = repr(aluminium)
    if key not in _CACHE:
        station = build_stiffness_probe(aluminium)
        status, _, context = simulate(station, aluminium, progress=False)
        estimate = collect_log(station, context)["estimate"][-1]
        if status != "ok" or not estimate[ESTIMATE["done"]]:
            raise RuntimeError(
                "the aluminium calibration probe did not finish: the arm never reached the upper torque level"
            )
        _CACHE[key] = float(
            estimate[ESTIMATE["total_stiffness_n_per_m"]] / estimate[ESTIMATE["arm_stiffness_n_per_m"]]
        )
    return _CACHE[key]
