"""An arm a scenario names by its model file (`arm_model:`, arms/model_file.py): the Franka Panda
described in the scenario alone, from the example-robot-data package's installed URDF, is the
same plant as the built-in `panda` and runs the contact_isolation task; what cannot be is a
one-line error naming the key."""

import numpy as np
import pytest

from tactile_drake.arms import arm_description
from tactile_drake.arms.panda import PANDA_TORQUE_LIMITS_NM, example_robot_data_share
from tactile_drake.arms.parse import arm_model_plant
from tactile_drake.core.scenario import ScenarioError
from tactile_drake.runs.runner import run
from tactile_drake.tasks.scenario_file import load_scenario, load_scenario_text


def my_arm(name="my_panda", **changes) -> str:
    fields = {
        "model": "package://example-robot-data/robots/panda_description/urdf/panda_collision.urdf",
        "packages": {"example-robot-data": str(example_robot_data_share())},
        "base_frame": "panda_link0",
        "joints": [f"panda_joint{k}" for k in range(1, 8)],
        "contact_links": [f"panda_link{k}" for k in range(1, 8)] + ["panda_hand"],
        "welded_joints": ["panda_finger_joint1", "panda_finger_joint2"],
        "joint_torque_limits_nm": list(PANDA_TORQUE_LIMITS_NM),
    }
    fields.update(changes)
    lines = [f"arm: {name}", "task: contact_isolation", "duration_s: 1.8", "arm_model:"]
    lines += [f"  {key}: {value!r}".replace("'", '"') for key, value in fields.items()]
    lines += [
        "sensor: {nonlinearity_fraction_of_full_scale: 0.001, noise_fraction_of_full_scale: 0.0005, quantization_bits: 16, calibration_curve: false}",
        "isolation:",
        "  pushes: [{link: panda_hand, point_m: [0.0, 0.05, 0.0], direction: [1.0, 0.0, 0.0], start_s: 0.3, duration_s: 1.2, press_m: 0.03}]",
    ]
    return "\n".join(lines)


def test_the_scenarios_arm_is_the_built_in_panda():
    scenario = load_scenario_text(my_arm())
    assert scenario.arm == "my_panda" and arm_description("my_panda").joint_torque_limits_nm == PANDA_TORQUE_LIMITS_NM
    mine, builtin = arm_model_plant("my_panda")[0], arm_model_plant("panda")[0]
    assert mine.num_positions() == builtin.num_positions() == 7 and mine.num_actuators() == 7
    q = np.radians([10.0, -30.0, 5.0, -100.0, 20.0, 90.0, 40.0])
    contexts = [p.CreateDefaultContext() for p in (mine, builtin)]
    for plant, context in zip((mine, builtin), contexts):
        plant.SetPositions(context, q)
    np.testing.assert_allclose(mine.CalcMassMatrix(contexts[0]), builtin.CalcMassMatrix(contexts[1]), atol=1e-12)
    np.testing.assert_allclose(mine.CalcGravityGeneralizedForces(contexts[0]), builtin.CalcGravityGeneralizedForces(contexts[1]), atol=1e-12)


def test_the_scenarios_arm_runs_the_contact_isolation(tmp_path):
    s = run(load_scenario_text(my_arm()), tmp_path, progress=False, plots=False).summary
    assert s["status"] == "ok" and s["arm"] == "my_panda" and s["contact_isolation_success"]
    (push,) = s["pushes"]
    assert push["detected"] and push["link_index_named"] == push["link_index_true"] == 6


def test_a_model_file_given_by_its_path_relative_to_the_scenario(tmp_path):
    """A path, relative to the scenario file's folder: a copy of the URDF whose package:// meshes
    still resolve through `packages`."""
    source = example_robot_data_share() / "robots" / "panda_description" / "urdf" / "panda_collision.urdf"
    (tmp_path / "arm").mkdir()
    (tmp_path / "arm" / "panda.urdf").write_text(source.read_text())
    (tmp_path / "scenario.yaml").write_text(my_arm(name="path_panda", model="arm/panda.urdf"))
    scenario = load_scenario(tmp_path / "scenario.yaml")
    assert arm_description(scenario.arm).model_url == (tmp_path / "arm" / "panda.urdf").resolve().as_uri()


@pytest.mark.parametrize("name, changes, message", [
    ("my_panda", {"model": "no/such/arm.urdf"}, r"^arm_model.model: .*no/such/arm.urdf is not a file"),
    ("my_panda", {"model": "package://nowhere/arm.urdf"}, r"^arm_model.model: .*names the package 'nowhere'"),
    ("my_panda", {"joints": ["panda_joint1", "elbow"], "joint_torque_limits_nm": [87.0, 87.0]}, r"^arm_model.joints: elbow not in the model"),
    ("my_panda", {"joint_torque_limits_nm": [87.0]}, r"^arm_model.joint_torque_limits_nm: one rated torque per joint \(7\)"),
    ("my_panda", {"packages": {"example-robot-data": "/no/such/folder"}}, r"^arm_model.packages.example-robot-data: /no/such/folder is not a folder"),
    ("wam", {}, r"^arm: 'wam' is a built-in arm"),
])
def test_what_cannot_be_an_arm_is_refused_naming_the_key(name, changes, message):
    with pytest.raises(ScenarioError, match=message):
        load_scenario_text(my_arm(name=name, **changes))


def test_a_refused_arm_is_not_left_in_the_registry():
    with pytest.raises(ScenarioError, match="arm_model.joints"):
        load_scenario_text(my_arm(name="half_panda", joints=["panda_joint1", "elbow"], joint_torque_limits_nm=[87.0, 87.0]))
    with pytest.raises(ValueError, match="unknown arm 'half_panda'"):
        arm_description("half_panda")
