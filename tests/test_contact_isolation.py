"""The contact_isolation task on the Franka Panda (examples/scenarios/panda_contact_isolation.yaml):
the pushers' formulas against numbers, the scenario's checks, and the task end to end against the
plant's truth.

Tolerances: each of the three pushes detected within 30 ms of the truth's first contact; its link
named as the truth's; the observer's external torques within 0.15 N m of the truth's (the
generalized contact forces on the arm) over the held part of each push, against 3.3-3.5 N m of
torque; no flag raised away from a contact. The contact point: on the hand within 2 cm of the
truth's centre of pressure and its force within 20 %; on links 3 and 4 flagged ambiguous, with a
candidate within 1 cm of the truth.
"""

import dataclasses

import numpy as np
import pytest

from tactile_drake.base.paths import examples_dir
from tactile_drake.core.scenario import ScenarioError
from tactile_drake.runs.runner import run
from tactile_drake.tasks.contact_isolation_scores import false_alarms
from tactile_drake.tasks.contact_isolation_spec import PushSpec
from tactile_drake.tasks.scenario_file import load_scenario, load_scenario_text
from tactile_drake.world.pushers import Push, pusher_target_m, surface_entry_m
from tactile_drake.world.truth import TRUTH

SCENARIO = examples_dir() / "scenarios" / "panda_contact_isolation.yaml"


def test_surface_entry_of_a_line_through_a_sphere():
    """A ball of radius 0.1 m at the origin, the line through (0, 0.06, 0) along +x: it enters at
    x = -sqrt(0.1^2 - 0.06^2) = -0.08, so s = 0.08 before the point; through a point outside
    the ball (x = -0.2), s = -0.12 (the entry lies past the point); a line that misses it: an
    error."""
    ball = lambda p: float(np.linalg.norm(p)) - 0.1
    assert surface_entry_m(ball, np.array([0.0, 0.06, 0.0]), [1.0, 0.0, 0.0]) == pytest.approx(0.08, abs=2e-6)
    assert surface_entry_m(ball, np.array([-0.2, 0.06, 0.0]), [1.0, 0.0, 0.0]) == pytest.approx(-0.12, abs=2e-6)
    with pytest.raises(ValueError, match="misses the link"):
        surface_entry_m(ball, np.array([0.0, 0.2, 0.0]), [1.0, 0.0, 0.0])


def test_the_pushers_path():
    push = Push("p", "panda_link4", np.zeros(3), np.array([1.0, 0.0, 0.0]), start_s=1.0, duration_s=1.0, press_m=0.03, approach_m=0.04, ramp_s=0.2, radius_m=0.02, material="rubber")
    path = pusher_target_m(push)
    at = lambda t: float(path.value(t)[0, 0])
    assert at(0.5) == at(1.0) == 0.0
    assert at(1.2) == pytest.approx(0.07) and at(1.5) == pytest.approx(0.07) and at(1.8) == pytest.approx(0.07)
    assert 0.0 < at(1.1) < 0.07 and at(2.0) == pytest.approx(0.0, abs=1e-12)


def test_a_false_alarm_is_a_flag_raised_away_from_contact():
    t = np.arange(0.0, 1.0, 0.001)
    force = np.where((t > 0.2) & (t < 0.4), 5.0, 0.0)
    flag = ((t > 0.21) & (t < 0.5)) | ((t > 0.8) & (t < 0.82))  # late to fall after 0.4: the lag; 0.8: an alarm
    truth = np.zeros((len(t), TRUTH.size))
    truth[:, TRUTH["force_n"]] = force
    assert false_alarms({"time_s": t, "contact_truth": truth, "contact": flag[:, None].astype(float)}) == [pytest.approx(0.801)]


@pytest.mark.parametrize("change, message", [
    ("pushes: [{link: panda_link9}]", r"isolation.pushes\[0\].link: 'panda_link9' is not a link of panda"),
    ("pushes: [{direction: [0, 0, 0]}]", r"isolation.pushes\[0\].direction: must not be zero"),
    ("pushes: [{start_s: 5.5}]", r"isolation.pushes\[0\]: the push must lie within the run"),
    ("hold_pose_deg: [0, 0]", r"isolation.hold_pose_deg: expected 7 numbers"),
])
def test_bad_isolation_sections_name_their_key(change, message):
    with pytest.raises(ScenarioError, match=message):
        load_scenario_text(f"arm: panda\ntask: contact_isolation\nduration_s: 6\nisolation: {{{change}}}")


def test_a_pusher_that_would_park_inside_the_arm_is_refused(tmp_path):
    """Link 4 pushed along +x 8 cm out along its own x: the pusher's park, 6 cm before the line's
    entry into link 4, lies inside the links before it."""
    scenario = load_scenario(SCENARIO)
    spec = dataclasses.replace(scenario.spec, pushes=[PushSpec(link="panda_link4", point_m=[0.08, 0.0, 0.0], direction=[1.0, 0.0, 0.0], start_s=0.5, duration_s=1.0)])
    with pytest.raises(ScenarioError, match=r"isolation.pushes\[0\]: its pusher would park"):
        run(dataclasses.replace(scenario, spec=spec), tmp_path, progress=False, plots=False)


@pytest.fixture(scope="module")
def isolation_run(tmp_path_factory):
    return run(load_scenario(SCENARIO), tmp_path_factory.mktemp("isolation"), progress=False)


@pytest.mark.xdist_group("isolation_run")  # one run of the scenario per worker: keep its readers on one
def test_each_push_is_detected_on_its_link_and_its_torques_match_the_truth(isolation_run):
    s = isolation_run.summary
    assert s["status"] == "ok" and s["contact_isolation_success"]
    assert len(s["pushes"]) == 3 and all(p["contact_true"] for p in s["pushes"])
    for p in s["pushes"]:
        assert p["detected"] and 0.0 <= p["detection_latency_s"] <= 0.03
        assert p["link_index_named"] == p["link_index_true"]
        assert 8.0 <= p["force_n"] <= 25.0
        assert p["external_torque_error_max_nm"] <= 0.15 and p["external_torque_true_max_nm"] >= 3.0
    assert [p["link_index_true"] for p in s["pushes"]] == [2, 3, 6]  # link 3, link 4, the hand on link 7
    assert s["false_alarm_times_s"] == [] and s["pushes_detected"] == s["pushes_link_exact"] == 3


@pytest.mark.xdist_group("isolation_run")  # one run of the scenario per worker: keep its readers on one
def test_the_contact_point_is_found_where_the_torques_tell_and_flagged_where_they_do_not(isolation_run):
    """The hand (seven joints before the contact): one point, within 2 cm of the truth's centre of
    pressure (the surface is sampled every 1 cm, and the centre of pressure lies in the
    hydroelastic overlap), its force within 20 % of the truth's. Links 3 and 4 (three and four
    joints, five unknowns): ambiguous, their candidate sets spread over more than 2 cm and
    holding a point within 1 cm of the truth."""
    link3, link4, hand = isolation_run.summary["pushes"]
    assert not hand["point_ambiguous"] and hand["point_error_m"] <= 0.02
    force, true_force = np.array(hand["force_estimated_W_n"]), np.array(hand["force_true_W_n"])
    assert np.linalg.norm(force - true_force) <= 0.2 * np.linalg.norm(true_force)
    for push in (link3, link4):
        assert push["point_ambiguous"] and push["point_candidates_spread_m"] > 0.02 and push["point_candidates"] > 1
        assert push["point_candidate_nearest_truth_m"] <= 0.01


@pytest.mark.xdist_group("isolation_run")  # one run of the scenario per worker: keep its readers on one
def test_the_observer_never_flags_the_free_arm(isolation_run):
    """Before the first push and between pushes (away from each contact's ends by 0.3 s, the
    residual's decay), no joint is flagged and every residual stays under its threshold."""
    log = isolation_run.log
    t, force = log["time_s"], log["contact_truth"][:, TRUTH["force_n"]]
    touching = np.flatnonzero(force > 0)
    free = np.ones(len(t), bool)
    for i in touching:
        free &= np.abs(t - t[i]) > 0.3
    free &= t > 0.1
    assert free.sum() > 500
    assert not log["contact_flags"][free].any()
    assert np.all(np.abs(log["external_torque_nm"][free]) < log["threshold_nm"][free])


@pytest.mark.full
def test_free_motion_at_up_to_one_radian_a_second_raises_no_flag(tmp_path):
    """The Panda swinging freely for 30 s (panda_free_motion.yaml: every joint 10-20 degrees about
    the hold pose, at up to 1 rad/s), its observer's model 5 % off: no flag, and every residual
    under its threshold, which allows for the model's error of the whole inverse dynamics in
    motion. Measured: the joints at up to 0.44-1.0 rad/s, the residual at most 0.06-0.30 of its
    threshold (joint 7 the most), no flag; under a minute of wall time."""
    result = run(load_scenario(examples_dir() / "scenarios" / "panda_free_motion.yaml"), tmp_path, progress=False, plots=False)
    s = result.summary
    assert s["status"] == "ok" and s["max_contact_force_n"] == 0.0
    assert s["max_joint_speed_rad_per_s"] >= 0.9  # the motion is what it says
    assert not s["contact_detected"] and s["false_alarm_times_s"] == [] and s["contact_isolation_success"]
    log = result.log
    sampled = log["time_s"] > 0.0  # the first row is published before the observer's first sample
    assert np.all(np.abs(log["external_torque_nm"][sampled]) < log["threshold_nm"][sampled])
