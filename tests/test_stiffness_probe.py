"""The stiffness probe end to end: the estimate, the class and the contact point against the truth
for each material (seed 000 III-B), with k_r from the arm's model at the contact."""

import numpy as np
import pytest

from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.core.scoring import SUMMARY_KEYS
from tactile_drake.runs.runner import run

from conftest import ROOT, full_tier_except

PROBE = ROOT / "examples" / "scenarios" / "stiffness_probe_wood.yaml"
CLASS = {"sponge": "safe", "rubber_sponge": "safe", "rubber": "dangerous", "wood": "dangerous", "aluminium": "dangerous"}


@pytest.mark.parametrize("material", full_tier_except(["sponge", "rubber_sponge", "rubber", "wood", "aluminium"], "wood"))
def test_probe_estimates_against_truth(tmp_path, material):
    scenario = load_scenario(PROBE)
    scenario.objects[0].material = material
    summary = run(scenario, tmp_path, progress=False).summary
    assert set(SUMMARY_KEYS) <= set(summary)
    assert summary["status"] == "ok" and summary["contact_detected"]
    assert summary["classification"] == CLASS[material]
    assert summary["classification_true"] == CLASS[material]
    assert summary["contact_point_error_m"] <= 0.005
    if material == "aluminium":  # far stiffer than the arm: a lower bound, below the truth
        assert summary["stiffness_lower_bound"]
        assert summary["stiffness_estimate_n_per_m"] < summary["stiffness_true_n_per_m"]
    else:
        # Measured on wood: 5.3 % low. The post's facets (5.3 mm, 7.6 degrees of arc) tilt its
        # force 2.15 degrees off the forearm's normal; the axial part, which no joint in the plane
        # tells from a normal force further out, moves the torque-ratio distance 2.5 mm out and
        # loads the shoulder beyond the model's k_r.
        assert not summary["stiffness_lower_bound"]
        assert summary["stiffness_estimate_n_per_m"] == pytest.approx(summary["stiffness_true_n_per_m"], rel=0.08)
    # Detected after the true first contact: no false flag during the approach.
    assert summary["first_contact_time_s"] >= summary["first_contact_time_true_s"]


def post_position_m(distance_from_elbow_m, gap_m=0.002):
    """Centre of the 0.04 m post that the forearm meets at this distance from the elbow, with the
    arm at joint 1 = joint 4 = 30 degrees (the scenario's contact pose)."""
    t1, t4 = np.radians(30.0), np.radians(30.0)
    elbow = 0.308 * np.array([np.sin(t1), 0.0, -np.cos(t1)])
    axis = np.array([np.sin(t1 + t4), 0.0, -np.cos(t1 + t4)])
    motion = -np.array([np.cos(t1 + t4), 0.0, np.sin(t1 + t4)])
    return elbow + distance_from_elbow_m * axis + (0.030 + 0.040 + gap_m) * motion


def test_post_position_matches_the_example():
    np.testing.assert_allclose(post_position_m(0.12), [0.2219, 0.0, -0.3891], atol=1e-4)


OUT_OF_PLANE = ROOT / "examples" / "scenarios" / "stiffness_probe_out_of_plane.yaml"


def test_the_out_of_plane_post_is_where_the_in_plane_one_is_on_the_tilted_forearm():
    """The out-of-plane scene's post: 0.12 m from the elbow, 2 mm below the forearm at joint 4 =
    30 degrees, with joint 2 at 20 degrees (the in-plane post's place in the forearm's own frame:
    along its axis, along the point's motion as the elbow turns down), its axis the normal of the
    forearm's plane of motion."""
    from pydrake.math import RollPitchYaw

    from tactile_drake.perception.arm_model import ArmModel

    model, post = ArmModel("tsetserukou"), load_scenario(OUT_OF_PLANE).objects[0]
    q = np.radians([30.0, 20.0, 0.0, 30.0])
    elbow, tip = model.forearm_line_m(q)
    axis = (tip - elbow) / np.linalg.norm(tip - elbow)
    point, J = model.forearm_point_jacobian(q, 0.12)
    motion = -J[:, 3] - (-J[:, 3] @ axis) * axis
    motion /= np.linalg.norm(motion)
    np.testing.assert_allclose(post.position_m, point + (0.030 + 0.040 + 0.002) * motion, atol=2e-4)
    post_axis = RollPitchYaw(np.radians(post.rpy_deg)).ToRotationMatrix().matrix()[:, 2]
    assert abs(post_axis @ np.cross(axis, motion)) == pytest.approx(1.0, abs=1e-4)
    assert post.position_m[1] > 0.15  # beside the vertical plane y = 0


def test_probe_out_of_the_arm_s_plane_locates_the_contact_in_3d(tmp_path):
    """Joint 2 holds the upper arm 20 degrees out of the vertical plane; the elbow presses the
    forearm into a wooden post beside that plane (0.15 m from it). The contact point, from all four
    joints' torques, within 5 mm of the truth (measured 2.6 mm); the stiffness within 8 % (measured
    5.0 % low, as the in-plane probe's 5.3 %), dangerous."""
    summary = run(load_scenario(OUT_OF_PLANE), tmp_path, progress=False).summary
    assert summary["status"] == "ok" and summary["contact_detected"]
    assert summary["contact_points_true_m"][0][1] > 0.1  # the truth is out of the plane
    assert summary["contact_point_error_m"] <= 0.005
    assert summary["classification"] == summary["classification_true"] == "dangerous"
    assert not summary["stiffness_lower_bound"]
    assert summary["stiffness_estimate_n_per_m"] == pytest.approx(summary["stiffness_true_n_per_m"], rel=0.08)


@pytest.mark.full
@pytest.mark.parametrize(
    "distance_m, material",
    [(0.06, "sponge"), (0.06, "wood"), (0.18, "sponge"), (0.18, "wood"), (0.12, {"stiffness_n_per_m": 300.0}), (0.12, {"stiffness_n_per_m": 8000.0})],
)
def test_probe_along_the_forearm_and_custom_stiffness(tmp_path, distance_m, material):
    """Anywhere on the middle 60 % of the forearm (0.048-0.193 m), and for custom stiffnesses.
    Nearer the elbow the contact moves more slowly at the same 3 deg/s, so the run is longer (the
    estimate is rate-dependent: at 6 deg/s wood comes out 20 % high)."""
    from tactile_drake.world.object_spec import CustomMaterial

    scenario = load_scenario(PROBE)
    scenario.objects[0].position_m = post_position_m(distance_m).tolist()
    scenario.duration_s = 2.6 + 5.4 * max(1.0, 0.12 / distance_m)
    scenario.objects[0].material = CustomMaterial(**material) if isinstance(material, dict) else material
    summary = run(scenario, tmp_path, progress=False).summary
    assert summary["stiffness_estimate_n_per_m"] == pytest.approx(summary["stiffness_true_n_per_m"], rel=0.15)
    assert summary["classification"] == summary["classification_true"]
    assert summary["contact_point_error_m"] <= 0.005


@pytest.mark.full
@pytest.mark.parametrize("material", ["wood", "rubber"])
@pytest.mark.parametrize("distance_m", [0.06, 0.09, 0.12, 0.15, 0.18, 0.20])
def test_probe_along_the_forearm_within_five_percent_or_a_bound(tmp_path, distance_m, material):
    """From 0.06 to 0.20 m from the elbow on wood and on rubber: the estimate within 5 % of the
    truth wherever it is reported as measured, and measured wherever the truth is at most 3 k_r
    there (k_r falls from about 1550 to 640 N/m along the forearm, as 1 / P_C^2 at the elbow).
    Beyond, a lower bound under the truth, classed dangerous. Measured: wood +1.4, +1.4, -4.4,
    -2.1 % to 0.15 m (3.2 k_r), bounds at 0.18 and 0.20 m (3.8 and 4.3 k_r: 2356 and 2327 N/m
    against 2767); rubber +0.7, +4.7, -4.0, -2.4, -4.6 % to 0.18 m (3.4 k_r), a bound at 0.20 m
    (3.8 k_r)."""
    scenario = load_scenario(PROBE)
    scenario.objects[0].position_m = post_position_m(distance_m).tolist()
    scenario.duration_s = 2.6 + 5.4 * max(1.0, 0.12 / distance_m)
    scenario.objects[0].material = material
    s = run(scenario, tmp_path, progress=False, plots=False).summary
    truth, estimate, k_r = s["stiffness_true_n_per_m"], s["stiffness_estimate_n_per_m"], s["arm_stiffness_n_per_m"]
    if s["stiffness_lower_bound"]:
        assert truth > 3.0 * k_r
        assert estimate < truth
        assert s["classification"] == "dangerous"
    else:
        assert estimate == pytest.approx(truth, rel=0.05)
    assert s["contact_point_error_m"] <= 0.005


# Not sponge: its post wraps round the forearm by a centimetre at 2 N, and the slow settling of
# that push moves the lines' meeting by its change over a 1 degree turn: 19 mm at first, then
# 4.6-7 mm (left as it is: the rubber sponge is the softest post tested here).
@pytest.mark.parametrize("material", full_tier_except(["rubber_sponge", "wood", "aluminium"], "wood"))
def test_slide_along_the_post_finds_the_contact_where_the_lines_meet(tmp_path, material):
    """After the estimate the shoulder moves on at 1.5 deg/s, less the part that would press the
    post in or lift off it (the elbow turns with it), while the elbow trims the push to 2 N: the
    forearm rolls over the post and successive forearm lines meet at the contact (seed 000
    III-C, method (a)). Each point against the true contact then, within 5 mm
    (measured: 0.5-0.8 mm on the stiff posts, 3.7 mm on rubber sponge)."""
    scenario = load_scenario(PROBE)
    scenario.objects[0].material = material
    scenario.duration_s = 10.0
    scenario.spec.slide_velocity_deg_per_s = [1.5, 0.0, 0.0, 0.0]
    summary = run(scenario, tmp_path, progress=False, plots=False).summary
    assert len(summary["contact_points_lines_m"]) >= 4
    assert summary["contact_point_lines_error_max_m"] <= 0.005
    assert summary["max_contact_force_n"] < 10.0
