"""Tactile obstacle avoidance end to end (seed 000 section IV), against the truth.

Tolerances for (a) and (b): the tip within 1 cm of the target, the contact
force never over 10 N and its mean while following within 25 % of the set value, the B-spline
contour of the traced arc within 5 mm of the true surface, a box's vertex within 1 cm. The same
hold for (c), the table top, and (d), the reach into a box, alike.
"""

import functools
import json
from pathlib import Path

import pytest

from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.core.scoring import SUMMARY_KEYS
from tactile_drake.runs.runner import run
from tactile_drake.world.object_spec import CustomMaterial

from conftest import ROOT, full_tier_except

SCENARIOS = ROOT / "examples" / "scenarios"
MATERIALS = ("sponge", "rubber_sponge", "rubber", "wood", "aluminium")


@functools.lru_cache(maxsize=None)
def avoidance(shape: str, material: str, out_dir: str, shift_m=(0.0, 0.0), size_scale: float = 1.0):
    """The summary of the example avoidance with the obstacle's material, position and size changed."""
    scenario = load_scenario(SCENARIOS / f"avoid_{shape}.yaml")
    obstacle = scenario.objects[0]
    obstacle.material = material
    obstacle.position_m = [obstacle.position_m[0] + shift_m[0], 0.0, obstacle.position_m[2] + shift_m[1]]
    # The size in the arm's plane: a cylinder's radius, a box's x and z; not the depth along y.
    scaled = (0, 2) if shape == "box" else (0,)
    obstacle.size_m = [size * size_scale if i in scaled else size for i, size in enumerate(obstacle.size_m)]
    return run(scenario, out_dir, progress=False, plots=False).summary


@pytest.fixture(scope="module")
def out_dir(tmp_path_factory):
    return str(tmp_path_factory.mktemp("avoidance"))


def check_stiffness(summary):
    """The in-task k_o against the truth at the contact: within 10 % where the sensors and the
    arm model resolve it (the truth up to about 3.3 k_r), else a lower bound below the truth,
    classed dangerous."""
    estimate, truth = summary["stiffness_estimate_n_per_m"], summary["stiffness_true_n_per_m"]
    if summary["stiffness_lower_bound"]:
        assert estimate < truth and summary["classification"] == "dangerous"
    else:
        assert estimate == pytest.approx(truth, rel=0.10)


def check_reach_and_force(summary):
    assert summary["status"] == "ok" and summary["avoidance_outcome"] == "reached"
    assert summary["target_reached"], f"tip {summary['final_position_error_m']:.4f} m from the target"
    assert summary["final_position_error_m"] <= 0.01
    assert summary["max_contact_force_n"] <= 10.0
    setpoint = summary["contact_force_setpoint_n"]
    # held at the set force while the force loop holds it (the let-go as the target's way leaves
    # the object counts in mean_contact_force_n, not here)
    assert abs(summary["mean_holding_force_n"] - setpoint) <= 0.25 * setpoint
    assert summary["stages_reached"] == ["free", "back_off", "probe", "follow", "reached"]


# The default tier runs each task and scenario on one representative material (wood), and the
# cases with a code path of their own (the sponge box's pivot); the full tier the rest.
@pytest.mark.xdist_group("cylinder_wood")  # test_summary_has_the_design_keys reads the wood run
@pytest.mark.parametrize("material", full_tier_except(MATERIALS, "wood"))
def test_round_obstacle(material, out_dir):
    """(a) A log across the forearm's path: reached, force held, outline traced within 5 mm."""
    summary = avoidance("cylinder", material, f"{out_dir}/cylinder_{material}")
    check_reach_and_force(summary)
    check_stiffness(summary)
    assert len(summary["contact_points_estimated_m"]) >= 10
    assert summary["contour_error_max_m"] <= 0.005
    # the traced arc is a real part of the outline, not one spot, nor taken for a vertex
    assert summary["contour_traced_span_m"] >= 0.03
    assert summary["contour_pivot_time_s"] is None


@pytest.mark.parametrize("material", full_tier_except(MATERIALS, "sponge"))
def test_box_vertex(material, out_dir):
    """(b) A box on one edge: reached, force held, the arc traced over its vertex within 5 mm
    and the vertex found within 1 cm, where the touch lines meet."""
    summary = avoidance("box", material, f"{out_dir}/box_{material}")
    check_reach_and_force(summary)
    assert summary["contour_error_max_m"] <= 0.005
    assert summary["vertex_method"] == "touch_lines"
    assert summary["vertex_error_m"] <= 0.01
    if material == "sponge":  # its points trace no arc between the touch lines: a pivot
        assert summary["contour_pivot_time_s"] is not None
        # The raw points, each where the lines of 8 degrees of turn meet best: within the error
        # of the contact law's prior at a vertex, n = 2 where a vertex's is 3 (measured from
        # the true depth), which through the same secant k_o (210 N/m) at the set 2 N puts the
        # surface 27 - 18 = 9 mm short. Pairs of lines 2 degrees apart had scattered them along
        # the forearm, 25.6 mm off.
        assert summary["contact_points_error_max_m"] <= 0.010


@pytest.mark.xdist_group("cylinder_wood")
def test_summary_has_the_design_keys(out_dir):
    summary = avoidance("cylinder", "wood", f"{out_dir}/cylinder_wood")
    assert set(SUMMARY_KEYS) <= set(summary)
    written = json.loads(Path(out_dir, "cylinder_wood", "summary.json").read_text())
    assert written["contour_estimated_m"] and len(written["contour_estimated_m"][0]) == 3
    for key in ("contact_points_estimated_m", "contour_error_max_m", "contour_error_rms_m", "target_reached", "final_position_error_m", "max_contact_force_n", "mean_contact_force_n", "contact_force_setpoint_n"):
        assert written[key] is not None, key
    assert written["classification"] == written["classification_true"] == "dangerous"
    assert written["target_blocked_by"] is None  # the forearm met the log: followed, not blocked


# The obstacle moved and resized: shifts as fractions of its half-size in the arm's plane
# (the log's radius, the box's half-side), sizes scaled; no retuning.
VARIATIONS = {
    "30 % larger, 30 % lower": ((0.0, -0.3), 1.3),
    "30 % smaller, 30 % higher": ((0.0, 0.3), 0.7),
    "30 % further out": ((0.3, 0.0), 1.0),
    "30 % nearer": ((-0.3, 0.0), 1.0),
}
HALF_SIZE_M = {"cylinder": 0.09, "box": 0.06}


# Wood, and the extremes of stiffness each shape is tested on: the log in sponge and in aluminium,
# the box in sponge, rubber sponge and aluminium. Every material was measured once over the four
# variations, and all pass: the tip 0.2-1.2 mm from the target, mean force 1.61-2.07 N, at most
# 4.3 N, the log within 1.9 mm, the box's outline within 3.4 mm (the sponge box's, a pivot, 0.4-2.9
# mm; its points' own B-spline had been 1.9-10 mm off). The box's vertex, from the touch lines,
# within 7.5 mm on sponge, 3.2 mm on rubber sponge, 1.1 mm on wood and 0.5 mm on aluminium (from
# the cluster it had been within 22, 8.1, 2.1 and 1.4 mm). Before `press_sign`, two of the
# aluminium box's backed off the wrong way at a first touch near the elbow and stopped at 7.5 N.
ROBUSTNESS = [("cylinder", m) for m in ("sponge", "wood", "aluminium")] + [("box", m) for m in ("sponge", "rubber_sponge", "wood", "aluminium")]


@pytest.mark.full
@pytest.mark.parametrize("variation", sorted(VARIATIONS))
@pytest.mark.parametrize("shape, material", ROBUSTNESS)
def test_moved_and_resized_obstacle(shape, material, variation, out_dir):
    """+-30 % in position and size, with no retuning: reached, force held, the
    outline traced within 5 mm, the box's vertex within 1 cm where the touch lines meet."""
    (fx, fz), scale = VARIATIONS[variation]
    half = HALF_SIZE_M[shape]
    name = f"{shape}_{material}_{variation.replace(' ', '_')}"
    summary = avoidance(shape, material, f"{out_dir}/{name}", (fx * half, fz * half), scale)
    check_reach_and_force(summary)
    assert summary["contour_error_max_m"] <= 0.005
    if shape == "box":
        assert summary["vertex_method"] == "touch_lines"
        assert summary["vertex_error_m"] <= 0.01


@functools.lru_cache(maxsize=None)
def reach_into_box(material: str, out_dir: str):
    """The summary of the example reach into an open box, with its far wall's material."""
    scenario = load_scenario(SCENARIOS / "reach_into_box.yaml")
    far_wall = next(obj for obj in scenario.objects if obj.name == "far_wall")
    far_wall.material = material
    return run(scenario, out_dir, progress=False, plots=False).summary


# Not sponge: while the elbow probes, the forearm presses the soft corner in and slides off it
# down the wall's outer face, and the force never reaches the probe's upper level.
@pytest.mark.parametrize("material", full_tier_except([m for m in MATERIALS if m != "sponge"], "wood"))
def test_reach_into_a_box(material, out_dir):
    """(d) A cramped case: over the far wall's top and down into the box to a tip target, the
    wall's top traced within 5 mm; the near wall and the floor are not touched on the way. (The
    top is 3 cm wide and flat: the forearm slides across it, so there is no one vertex to find.)"""
    summary = reach_into_box(material, f"{out_dir}/box_opening_{material}")
    check_reach_and_force(summary)
    assert len(summary["contact_points_estimated_m"]) >= 10
    assert summary["contour_error_max_m"] <= 0.005
    # every true contact is on the far wall's top (x 0.31-0.34 m, z -0.30 m, pressed in up to a
    # centimetre), none on the near wall (x < 0.10 m) or the floor (z < -0.53 m)
    assert summary["contact_points_true_m"]
    assert all(x >= 0.30 and z >= -0.32 for x, _, z in summary["contact_points_true_m"])


@functools.lru_cache(maxsize=None)
def table_top(material: str, out_dir: str):
    """The summary of the example slide along a table top, with the table's material."""
    scenario = load_scenario(SCENARIOS / "table_top.yaml")
    scenario.objects[0].material = material
    return run(scenario, out_dir, progress=False, plots=False).summary


@pytest.mark.parametrize("material", full_tier_except(MATERIALS, "wood"))
def test_table_top(material, out_dir):
    """(c) The forearm's rounded tip slides along a table top (seed Fig. 8): reached, the force
    held, the top traced within 5 mm over at least 8 cm (the slide at force is 10-14 cm), the
    table's class right."""
    summary = table_top(material, f"{out_dir}/table_{material}")
    check_reach_and_force(summary)
    assert summary["contour_error_max_m"] <= 0.005
    assert summary["contour_traced_span_m"] >= 0.08
    assert summary["classification"] == summary["classification_true"]


# The extremes of stiffness and wood. Measured: the force peaks at 0.4 N on sponge, 1.4 N on wood
# and 4.2 N on aluminium (the impact of the approach at 6 deg/s).
@pytest.mark.parametrize("material", full_tier_except(("sponge", "wood", "aluminium"), "wood"))
def test_first_contact_on_the_upper_arm_blocks_the_target(material, out_dir):
    """A thin log under the upper arm. The shoulder feels it and the elbow does not:
    the tracker recognises the upper arm, turns the shoulder off the log and holds, the force
    kept small, and reports the target blocked rather than pushing on or faulting."""
    scenario = load_scenario(SCENARIOS / "avoid_upper_arm.yaml")
    scenario.objects[0].material = material
    summary = run(scenario, f"{out_dir}/upper_arm_{material}", progress=False, plots=False).summary
    assert summary["contact_link"] == "upper_arm"  # the truth: the scenario does what it says
    assert summary["status"] == "blocked" and summary["avoidance_outcome"] == "blocked"
    assert summary["stages_reached"] == ["free", "back_off", "blocked"]
    assert summary["target_blocked_by"] == "upper_arm"
    assert not summary["target_reached"]
    assert summary["max_contact_force_n"] <= 10.0
    # it holds off the object: no more than the set force and 1 N at the end
    assert summary["final_contact_force_n"] <= summary["contact_force_setpoint_n"] + 1.0


def test_an_outline_that_leads_away_from_the_target_blocks_it(out_dir):
    """A wooden post between the forearm and a target on its far side (avoid_post.yaml). The
    forearm meets the post's top corner, is probed and follows the post the way the target's rate
    leaves it, which turns the arm up and off the post, away from the target. Once the desired
    angles have come 20 degrees further from the target than the nearest they came, the tracker
    holds there: blocked by the outline, not a fault, and holding at no more than the set force
    and 1 N. Measured: led away at 19.4 s, holding 1.6 N (at most 3.1 N, the probe's rise)."""
    scenario = load_scenario(SCENARIOS / "avoid_post.yaml")
    summary = run(scenario, f"{out_dir}/post", progress=False, plots=False).summary
    assert summary["contact_link"] == "forearm"  # the truth: the forearm met the post
    assert summary["stages_reached"] == ["free", "back_off", "probe", "follow", "led_away"]
    assert summary["status"] == "blocked" and summary["target_blocked_by"] == "contour_leads_away"
    assert summary["fault_detected"] is None and not summary["target_reached"]
    assert summary["avoidance_success"] is True
    assert summary["max_contact_force_n"] <= 10.0
    assert 0.5 * summary["contact_force_setpoint_n"] <= summary["final_contact_force_n"] <= summary["contact_force_setpoint_n"] + 1.0
    # what it measured on the way holds against the truth: the post's corner, its stiffness
    assert summary["contact_points_error_max_m"] <= 0.005
    assert summary["stiffness_estimate_n_per_m"] == pytest.approx(summary["stiffness_true_n_per_m"], rel=0.10)


def test_a_long_reach_in_free_space_raises_no_phantom_contact(tmp_path):
    """The example's reach (the shoulder 55 to 10 degrees, the elbow 0 to 100) with the log far
    out of the way, for the first 12 s: no contact, so the tracker stays free. The shoulder's
    sensor carries the arm's weight, and its non-linearity drifted the tared momentum residual by
    0.025 Nm over this reach, which with its noise crossed the 0.04 Nm threshold at 11.5 s: a
    phantom contact whose back-off pressed low obstacles in up to 9-12 N and a fault stop (the
    robustness sweep's commonest failure). The sensors' calibration curve takes the drift out."""
    scenario = load_scenario(SCENARIOS / "avoid_cylinder.yaml")
    scenario.objects[0].position_m = [1.5, 0.0, -0.37]
    scenario.duration_s = 12.0
    summary = run(scenario, tmp_path, progress=False, plots=False).summary
    assert summary["stages_reached"] == ["free"]
    assert summary["first_contact_time_s"] is None


def test_a_log_the_target_leaves_at_once_is_brushed_past(tmp_path):
    """A log (radius 80 mm, 8.7 kN/m, 1.6 k_r at the contact) placed where the target's way leaves
    it within 3 degrees of the forearm's turn after the probe (a draw of the robustness study).
    The force loop holds it while it is in the way. Before the contact's place was judged by the
    force read at the place kept, |F| fell from 2.9 to 0.2 N within 0.5 s (mean 0.8 N): the
    torque ratio of so faint a contact put it anywhere on the forearm, and the loop pushed along
    a wrong normal. Then the target: brushed past, no outline to trace, a success."""
    scenario = load_scenario(SCENARIOS / "avoid_cylinder.yaml")
    log = scenario.objects[0]
    log.size_m = [0.0795, log.size_m[1]]
    log.position_m = [0.2413, 0.0, -0.3844]
    log.material = CustomMaterial(8682.9)
    summary = run(scenario, tmp_path, progress=False, plots=False).summary
    assert summary["avoidance_outcome"] == "brushed_past" and summary["avoidance_success"] is True
    assert summary["final_position_error_m"] <= 0.01 and summary["max_contact_force_n"] <= 10.0
    assert summary["holding_turn_deg"] < 4.0 and not summary["contact_points_estimated_m"]
    setpoint = summary["contact_force_setpoint_n"]
    assert abs(summary["mean_holding_force_n"] - setpoint) <= 0.25 * setpoint
