"""Scenario input: bad keys and values end with a one-line error naming the key, exit status 2."""

import json
import subprocess
import sys

import pytest

from tactile_drake.core.scenario import ScenarioError, perception_period_s
from tactile_drake.tasks.scenario_file import load_scenario_text
from tactile_drake.core.scoring import SUMMARY_KEYS

GOOD_OBJECT = "{name: block, shape: box, size_m: [0.1, 0.1, 0.1], position_m: [0.12, 0, -0.385], material: sponge}"


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "tactile_drake.cli", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.parametrize(
    "text, key",
    [
        ("colour: red", "colour"),
        ("duration_s: soon", "duration_s"),
        ("seed: 1.5", "seed"),
        (f"objects: [{GOOD_OBJECT[:-1]}, mass_kg: 2}}]", "objects[0].mass_kg"),
        ("objects: [{name: a, material: foam}]", "objects[0].material"),
        ("objects: [{name: a, material: {stiffness_n_per_m: -3000}}]", "objects[0].material.stiffness_n_per_m"),
        ("objects: [{name: a, material: {stiffness_n_per_m: .nan}}]", "objects[0].material.stiffness_n_per_m"),
        ("objects: [{name: a, material: {youngs_modulus_pa: -1.0}}]", "objects[0].material.youngs_modulus_pa"),
        ("objects: [{name: a, shape: cone}]", "objects[0].shape"),
        ("objects: [{name: a, shape: box, size_m: [0.1, 0.1]}]", "objects[0].size_m"),
        ("press: {force_setpoint_n: -1}", "press.force_setpoint_n"),
        ("task: tactile_avoidance\navoidance: {target_angles_deg: [0, 0, 0]}", "avoidance.target_angles_deg"),
        ("task: tactile_avoidance\navoidance: {target_angles_deg: [0, 0, 0, 90], inertia_kg_m2: [0.1, 0, 0.1, 0.1]}", "avoidance.inertia_kg_m2"),
        ("task: tactile_avoidance\navoidance: {target_tip_m: [0.3, 0.1, -0.2]}", "avoidance.target_tip_m"),
        ("arm: planar3\ntask: extended_impedance\nduration_s: 9\nextended_impedance: {controller: pid}", "extended_impedance.controller"),
        ("plant_config: {time_step: 0}", "plant_config.time_step"),
        ("plant_config: {time_stepp: 0.001}", "plant_config.time_stepp"),
        ("simulator_config: {target_realtime_rate: fast}", "simulator_config.target_realtime_rate"),
        ("perception_rate_hz: 0", "perception_rate_hz"),
        ("perception_rate_hz: 300", "perception_rate_hz"),  # 1 kHz sensors: not a whole fraction
        ("perception_rate_hz: 2000", "perception_rate_hz"),  # faster than the sensors
    ],
)
def test_bad_input_names_the_key(tmp_path, text, key):
    with pytest.raises(ScenarioError) as error:
        load_scenario_text(text)
    assert str(error.value).startswith(key)
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    result = _cli("run", str(path), "--out", str(tmp_path / "out"))
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0] and "Traceback" not in result.stderr


@pytest.mark.parametrize(
    "text, message",
    [
        # The old form: the plant's step at the top level, the planar wall's contact in its section.
        ("time_step_s: 0.002", "time_step_s: moved to plant_config.time_step"),
        ("arm: planar3\ntask: extended_impedance\nduration_s: 9\nextended_impedance: {contact_model: point}", "extended_impedance.contact_model: moved to plant_config.contact_model"),
        # Another task's section in a scenario.
        ("task: press\nprobe: {safety_torque_nm: 2.0}", "probe: the stiffness_probe task's section, in a scenario of the press task"),
        ("task: tactile_avoidance\navoidance: {target_angles_deg: [0, 0, 0, 90]}\npress: {}", "press: the press task's section, in a scenario of the tactile_avoidance task"),
    ],
)
def test_an_old_form_or_a_stray_section_is_a_one_line_error(text, message):
    with pytest.raises(ScenarioError) as error:
        load_scenario_text(text)
    assert str(error.value).startswith(message) and "\n" not in str(error.value)


def test_the_perception_period_is_a_whole_number_of_sensor_periods():
    assert perception_period_s(load_scenario_text("perception_rate_hz: 250")) == pytest.approx(0.004, abs=1e-15)
    assert perception_period_s(load_scenario_text("perception_rate_hz: 1000")) == pytest.approx(0.001, abs=1e-15)
    # With 2 ms sensors, 250 Hz is every second sample.
    assert perception_period_s(load_scenario_text("sensor: {period_s: 0.002}\nperception_rate_hz: 250")) == pytest.approx(0.004, abs=1e-15)


def test_the_plant_config_takes_the_arms_defaults_under_what_the_file_gives():
    """Unset fields are the arm's (1 ms, hydroelastic with fallback, SAP on the elastic arm; the
    planar arm's 40 us point contact, lagged); a field the file sets replaces only itself."""
    elastic = load_scenario_text("task: press")
    assert (elastic.plant_config.time_step, elastic.plant_config.contact_model, elastic.plant_config.discrete_contact_approximation) == (0.001, "hydroelastic_with_fallback", "sap")
    finer = load_scenario_text("task: press\nplant_config: {time_step: 0.0005}")
    assert (finer.plant_config.time_step, finer.plant_config.discrete_contact_approximation) == (0.0005, "sap")
    planar = load_scenario_text("arm: planar3\ntask: extended_impedance\nduration_s: 9")
    assert (planar.plant_config.time_step, planar.plant_config.contact_model, planar.plant_config.discrete_contact_approximation) == (4e-5, "point", "lagged")
    assert load_scenario_text("simulator_config: {target_realtime_rate: 1.0}").simulator_config.target_realtime_rate == 1.0


def test_press_on_custom_material_from_the_schema_alone(tmp_path):
    """A press scenario written from the scenario's schema runs and writes every summary key."""
    path = tmp_path / "press.yaml"
    path.write_text(
        "arm: tsetserukou\ntask: press\nduration_s: 2.5\nseed: 4\nobjects:\n"
        "  - name: pad\n    shape: box\n    size_m: [0.12, 0.10, 0.10]\n    position_m: [0.12, 0.0, -0.385]\n"
        "    rpy_deg: [0, 0, 0]\n    material: {stiffness_n_per_m: 3000}\n"
    )
    result = _cli("run", str(path), "--out", str(tmp_path / "out"), "--no-progress")
    assert result.returncode == 0, result.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert set(SUMMARY_KEYS) <= set(summary)
    assert summary["status"] == "ok" and summary["task"] == "press"
    assert summary["contact_detected"] is True
    assert (tmp_path / "out" / "log.npz").is_file() and (tmp_path / "out" / "press.png").is_file()
