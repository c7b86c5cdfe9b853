"""The ContourTracker in a small diagram: its stages from given observer and estimator signals."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from tactile_drake.arms.tsetserukou import TSETSERUKOU
from tactile_drake.control.contour_params import ContourTrackerParams
from tactile_drake.control.contour_state import BACK_OFF, BLOCKED, FAULT, FOLLOW, FREE, REACHED
from tactile_drake.control.contour_tracker import ContourTracker
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.contact_estimator import ESTIMATE

START = np.radians([55.0, 0.0, 0.0, 0.0])
TARGET = np.radians([45.0, 0.0, 0.0, 20.0])


def run_tracker(duration_s, contact=0.0, external=(0.0, 0.0, 0.0, 0.0), estimate=None, link=START, params=None, force_n=0.0, fault=0.0):
    params = params or ContourTrackerParams(
        target_rad=TARGET,
        moving_joints=np.array([1.0, 0.0, 0.0, 1.0]),
        speed_rad_per_s=np.radians(20.0),
        approach_speed_rad_per_s=np.radians(10.0),
        force_setpoint_n=2.0,
        nominal_stiffness_nm_per_rad=np.array([60.0, 60.0, 30.0, 30.0]),
        probe_joint=TSETSERUKOU.pressing_joint,
        fault_stiffness_ratio=TSETSERUKOU.default_gains.safe_stop_stiffness_ratio,
    )
    builder = DiagramBuilder()
    tracker = builder.AddSystem(ContourTracker(ArmModel("tsetserukou"), START, params))
    inputs = {
        "link_angles_rad": link,
        "contact": [contact],
        "external_torque_nm": external,
        "estimate": np.zeros(ESTIMATE.size) if estimate is None else estimate,
        "contact_distance_m": [0.1],
        "push_direction": [0.0, 0.0, 1.0],
        "contact_force_n": [force_n],
        "fault": [fault],
    }
    for name, value in inputs.items():
        source = builder.AddSystem(ConstantVectorSource(np.asarray(value, dtype=float)))
        builder.Connect(source.get_output_port(), tracker.GetInputPort(name))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration_s)
    context = tracker.GetMyContextFromRoot(simulator.get_context())
    return {name: tracker.GetOutputPort(name).Eval(context) for name in ("desired_angles_rad", "stage", "stiffness_nm_per_rad", "measure")}


def test_free_motion_heads_for_the_target_at_the_set_speed():
    """No contact: after the 0.1 s hold, a 0.5 s ramp and the 0.1 s rate lag, the desired angles
    move at 10 deg/s along the straight line to the target: by 1.5 s about 10 * (1.5 - 0.1 - 0.25
    - 0.1) = 10.5 degrees of the 22.4 to go."""
    out = run_tracker(1.5)
    moved = np.degrees(out["desired_angles_rad"] - START)
    direction = (TARGET - START) / np.linalg.norm(TARGET - START)
    np.testing.assert_allclose(moved / np.linalg.norm(moved), direction, atol=1e-6)
    assert np.linalg.norm(moved) == pytest.approx(10.5, abs=0.3)
    assert out["stage"][0] == FREE
    np.testing.assert_allclose(out["stiffness_nm_per_rad"], [60.0, 60.0, 30.0, 30.0])


def test_reaches_the_target_and_holds():
    out = run_tracker(4.0, link=TARGET)
    assert out["stage"][0] == REACHED
    np.testing.assert_allclose(out["desired_angles_rad"], TARGET, atol=np.radians(0.6))


def test_first_contact_backs_the_elbow_off_then_probes_stiffly():
    """A contact flag with the elbow pushed positive (the object resists a negative turn): the
    tracker backs the elbow off (positive) while the flag is up and does not measure."""
    out = run_tracker(1.0, contact=1.0, external=(0.0, 0.0, 0.0, 0.2))
    assert out["stage"][0] == BACK_OFF
    assert out["measure"][0] == 0.0
    assert out["desired_angles_rad"][3] > START[3]


def test_a_contact_the_elbow_does_not_feel_is_on_the_upper_arm():
    """The flag held from the first tick, the shoulder pushed (0.16 Nm) and the elbow not: after
    0.3 s of backing off the tracker calls it the upper arm (blocked) and turns the shoulder the
    way it is pushed at the set 20 deg/s through the 0.1 s lag, by 1 s 20 (0.7 - 0.1) = 12 deg.
    A forearm contact, the elbow feeling a quarter of the shoulder's torque, stays in back-off
    and leaves the shoulder where it was."""
    out = run_tracker(1.0, contact=1.0, external=(0.16, 0.0, 0.0, 0.0))
    assert out["stage"][0] == BLOCKED
    assert np.degrees(out["desired_angles_rad"][0] - START[0]) == pytest.approx(12.0, abs=0.2)
    out = run_tracker(1.0, contact=1.0, external=(0.16, 0.0, 0.0, 0.04))
    assert out["stage"][0] == BACK_OFF
    assert out["desired_angles_rad"][0] == pytest.approx(START[0])


def test_known_dangerous_object_is_followed_softly():
    """Once the estimate is known, a contact (flag up, 1 N) goes straight to following, with
    the dangerous class's stiffness, 0.3 times the nominal."""
    estimate = np.zeros(ESTIMATE.size)
    estimate[ESTIMATE["done"]] = 1.0
    estimate[ESTIMATE["object_stiffness_n_per_m"]] = 3000.0
    estimate[ESTIMATE["dangerous"]] = 1.0
    out = run_tracker(0.7, contact=1.0, estimate=estimate, force_n=1.0, external=(0.3, 0.0, 0.0, 0.1))
    assert out["stage"][0] == FOLLOW
    np.testing.assert_allclose(out["stiffness_nm_per_rad"], [18.0, 18.0, 9.0, 9.0])


def test_the_fault_monitors_flag_stops_the_tracker_softly():
    """With the monitor's flag up the tracker goes to its fault stage at once and stays: it
    holds the (estimated) link angles of that moment, with a tenth of the nominal stiffness."""
    link = START + np.radians([1.0, 0.0, 0.0, -2.0])
    out = run_tracker(0.5, link=link, fault=1.0)
    assert out["stage"][0] == FAULT
    np.testing.assert_allclose(out["desired_angles_rad"], link)
    np.testing.assert_allclose(out["stiffness_nm_per_rad"], [6.0, 6.0, 3.0, 3.0])


def test_the_safe_holds_command():
    """K (hold - theta_m) - D omega_m + tau_g: 3 N m/rad x 0.01 rad - 1.7 N m s/rad x 0.1 rad/s
    + 0.9 N m = 0.76 N m."""
    from tactile_drake.control.motor_loops import safe_hold_torque_nm

    assert safe_hold_torque_nm(0.51, 0.50, 0.1, 3.0, 1.7, 0.9) == pytest.approx(0.03 - 0.17 + 0.9)


def test_the_system_keeps_every_field_of_the_stage_machines_state():
    """Each TrackerState field is a state block of the system, so that what a stage keeps (the
    back-off's turn and peak, say) reaches the next tick."""
    import dataclasses

    from tactile_drake.control.contour_state import TrackerState

    tracker = ContourTracker(ArmModel("tsetserukou"), START, ContourTrackerParams(
        target_rad=TARGET, moving_joints=np.array([1.0, 0.0, 0.0, 1.0]), speed_rad_per_s=0.3,
        approach_speed_rad_per_s=0.1, force_setpoint_n=2.0, nominal_stiffness_nm_per_rad=np.array([60.0, 60.0, 30.0, 30.0]),
        probe_joint=TSETSERUKOU.pressing_joint,
        fault_stiffness_ratio=TSETSERUKOU.default_gains.safe_stop_stiffness_ratio,
    ))
    assert {field.name for field in dataclasses.fields(TrackerState)} <= set(tracker.block_names())
