"""Seed 002's task on the planar 4-link arm, two degrees of redundancy for the 2-D tip task
(examples/scenarios/extended_impedance_wall_4link.yaml), end to end against the truth.

The 3-link arm's criteria: free-motion tip RMS error <= 0.2 mm and the dwell's measured force
within 3 % of K_d K_e (x_d - x_wall) / (K_d + alpha K_e). Eq. 25 checked against the plant's own
mass matrix: the IDIC's Lambda_E decoupled to 1e-9, the general law's with W = I coupled; the
null velocity (both coordinates) following the one the controller asked to 2 % of its RMS.
"""

import dataclasses

import numpy as np
import pytest

from planar_null_motion import true_null_motion
from tactile_drake.base.paths import examples_dir
from tactile_drake.control.extended_impedance_law import diagnostics_layout
from tactile_drake.runs.runner import run
from tactile_drake.tasks.extended_impedance import true_tip_m
from tactile_drake.tasks.scenario_file import load_scenario

SCENARIO = examples_dir() / "scenarios" / "extended_impedance_wall_4link.yaml"
LAYOUT = diagnostics_layout(2)


@pytest.fixture(scope="module")
def idic_4link(tmp_path_factory):
    return run(load_scenario(SCENARIO), tmp_path_factory.mktemp("idic_4link"), progress=False, plots=False)


@pytest.mark.xdist_group("idic_4link")  # one run of the scenario per worker: keep its readers on one
def test_the_4link_arm_meets_the_3link_arms_criteria(idic_4link):
    s, log = idic_4link.summary, idic_4link.log
    assert s["status"] == "ok" and idic_4link.station.arm.num_joints == 4
    assert log["diagnostics"].shape[1] == LAYOUT.size
    assert s["free_rms_error_m"] <= 0.2e-3
    assert s["first_contact_time_true_s"] == pytest.approx(2.67, abs=0.01)
    assert abs(s["steady_force_n"] - s["steady_force_formula_n"]) <= 0.03 * s["steady_force_formula_n"]
    assert s["steady_force_n"] == pytest.approx(s["steady_force_true_n"], rel=0.005)
    assert s["lambda_e_offdiagonal_rel_from_plant"] < 1e-9
    # W = H: the impact leaves the two null rows alone (e_N'' + beta_N e_N' = 0).
    assert s["null_velocity_error_jump"] < 0.15
    # The truth's tip is the model file's lengths' (the scores' own path) at the dwell.
    np.testing.assert_allclose(true_tip_m(idic_4link.station, log)[-1], [0.65 + s["steady_penetration_m"], 0.0], atol=1e-3)


@pytest.mark.xdist_group("idic_4link")  # one run of the scenario per worker: keep its readers on one
def test_both_null_coordinates_follow_what_the_controller_asked(idic_4link):
    """Before the wall (0.1-2.5 s), from the plant's own state every 10th sample: x_N' = J_N q'
    (2 coordinates, the null basis weighted by H at the true angles and rates) follows the
    desired x_Nd' of the controller's diagnostics to 2 % of its RMS, each coordinate, and the
    manipulability of the true angles rises by at least half (0.16 to 0.32 m^2 here)."""
    free, actual, manipulabilities = true_null_motion(idic_4link, 0.1, 2.5)
    desired = idic_4link.log["diagnostics"][free][:, LAYOUT["null_velocity_desired_rad_per_s"]]
    rms = lambda x: np.sqrt(np.mean(np.square(x), axis=0))
    assert np.all(rms(desired) > 0.2)  # rad/s: both coordinates are under way
    assert np.all(rms(actual - desired) <= 0.02 * rms(desired))
    assert manipulabilities[-1] >= 1.5 * manipulabilities[0]


@pytest.mark.xdist_group("idic_4link")  # one run of the scenario per worker: keep its readers on one
def test_w_identity_couples_the_4link_arms_null_motion(idic_4link, tmp_path):
    """The general law with W = I (up to 0.5 s past the first impact): Lambda_E's coupling block,
    seen with the plant's mass matrix, is not zero, and the impact reaches the null motion: a
    jump several times the IDIC's."""
    scenario = load_scenario(SCENARIO)
    scenario = dataclasses.replace(scenario, duration_s=3.2, spec=dataclasses.replace(scenario.spec, controller="general", weighting="identity"))
    s = run(scenario, tmp_path, progress=False, plots=False).summary
    assert s["status"] == "ok" and s["free_rms_error_m"] <= 0.2e-3
    assert s["lambda_e_offdiagonal_rel_from_plant"] > 0.05
    assert s["null_velocity_error_jump"] > 5 * idic_4link.summary["null_velocity_error_jump"]
