"""System level: the sensors in a static hold, and the press demo end to end against the truth."""

import json

import numpy as np
import pytest
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator

from tactile_drake.tasks.scenario_file import load_scenario_text
from tactile_drake.core.scoring import SUMMARY_KEYS, true_force_n
from tactile_drake.core.simulation import collect_log
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.runs.diagrams import build_station
from tactile_drake.world.materials import LIBRARY


def test_static_hold_sensor_reads_spring_and_gravity():
    """No object, no motion (the approach is a negligible 1e-6 deg/s): after 1 s the reading
    equals k_s (theta_m - theta_l) and the model gravity torque within the sensor's accuracy
    (2.5 % FS non-linearity plus 4 sigma of noise)."""
    scenario = load_scenario_text(
        "duration_s: 1.0\npress: {start_angles_deg: [30, 10, 20, 60], approach_velocity_deg_per_s: [0, 0, 0, 1.0e-6]}"
    )
    station = build_station(scenario)
    simulator = Simulator(station.diagram)
    context = simulator.get_mutable_context()
    station.diagram.SetRandomContext(context, RandomGenerator(1))
    simulator.AdvanceTo(1.0)
    log = collect_log(station, context)
    arm = station.arm
    x = log["plant_state"][-200:]
    q = x[:, : arm.num_positions]
    deflection = q[:, arm.motor_q] - q[:, arm.link_q]
    spring = arm.params.spring_stiffness_nm_per_rad * deflection
    reading = log["measured_torque_nm"][-200:]
    fs = arm.params.sensor_full_scale_nm
    accuracy = 0.025 * fs + 4 * 0.0005 * fs + 2 * fs / 4096
    assert np.all(np.abs(reading - spring) < accuracy)
    # The truth port carries the same spring torque (damping adds nothing at rest).
    np.testing.assert_allclose(log["spring_torque_nm"][-200:], spring, atol=1e-3)
    gravity = ArmModel().torque_nm(q[-1, arm.link_q])
    assert np.all(np.abs(reading.mean(axis=0) - gravity) < accuracy)
    # Nothing touches the arm and it holds still; the motors jitter a little on the encoders'
    # quantised rates (7.9e-6 rad per 1 ms sample is 7.9e-3 rad/s).
    assert true_force_n(log).max() == 0.0
    v = x[:, arm.num_positions :]
    assert np.abs(v[:, arm.link_v]).max() < 5e-3
    assert np.abs(v[:, arm.motor_v]).max() < 0.05


@pytest.mark.xdist_group("press_run")  # one run of the demo per worker: keep its readers on one
def test_press_demo_against_truth(press_run):
    out, result = press_run
    summary = json.loads((out / "summary.json").read_text())
    assert set(SUMMARY_KEYS) <= set(summary)
    assert summary["status"] == "ok" and summary["contact_detected"]
    assert summary["contact_link"] == "forearm"
    # Detected after the true first contact (no false flag in free motion), within 0.5 s on sponge.
    assert summary["first_contact_time_true_s"] <= summary["first_contact_time_s"] <= summary["first_contact_time_true_s"] + 0.5
    # Holds the set force within 15 % (the sensor's non-linearity and the nominal lever).
    assert summary["mean_contact_force_n"] == pytest.approx(summary["contact_force_setpoint_n"], rel=0.15)
    assert summary["max_contact_force_n"] < 1.2 * summary["contact_force_setpoint_n"]
    # The probe at the true contact sees the sponge's library stiffness (the block is a reference block turned).
    assert summary["stiffness_true_n_per_m"] == pytest.approx(LIBRARY["sponge"].stiffness_n_per_m, rel=0.05)
    assert summary["classification_true"] == "safe"
    centroid = np.array(summary["contact_points_true_m"][0])
    assert centroid[0] == pytest.approx(0.12, abs=0.01)
    for name in ("press.png", "log.npz"):
        assert (out / name).is_file()


def test_contact_resolution_scale_multiplies_every_hint():
    """The scenario's contact_resolution_scale doubles the arm's 2 mm and the objects' 10 mm."""
    from tactile_drake.world.objects import OBJECT_MESH_RESOLUTION_M

    def hints(scale):
        scenario = load_scenario_text(
            f"contact_resolution_scale: {scale}\nobjects: [{{name: block, shape: box, size_m: [0.1, 0.1, 0.1], position_m: [0.12, 0, -0.385], material: sponge}}]"
        )
        station = build_station(scenario)
        inspector = station.diagram.GetSubsystemByName("scene_graph").model_inspector()
        found = {}
        for geometry in inspector.GetAllGeometryIds():
            props = inspector.GetProximityProperties(geometry)
            if props is not None and props.HasProperty("hydroelastic", "resolution_hint"):
                frame = inspector.GetName(inspector.GetFrameId(geometry))
                found[(frame, inspector.GetName(geometry))] = props.GetProperty("hydroelastic", "resolution_hint")
        return found

    one, two = hints(1.0), hints(2.0)
    block = ("world", "block")
    assert one[block] == OBJECT_MESH_RESOLUTION_M and two[block] == 2 * OBJECT_MESH_RESOLUTION_M
    arm = [key for key in one if key[0].startswith("tsetserukou::")]
    assert {frame for frame, _ in arm} == {"tsetserukou::upper_arm", "tsetserukou::forearm"}
    assert all(one[key] == 0.002 and two[key] == 0.004 for key in arm)
