"""The joint impedance controller in a small diagram: the arm pushes its forearm into a wooden post
with a commanded elbow offset, and holds the force its stiffness gives (seed 000 eq. 10)."""

import numpy as np
import pytest
from pydrake.common import RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from tactile_drake.control.joint_impedance import stiffness_for_class
from tactile_drake.control.joint_impedance_controller import JointImpedanceController
from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.core.station import add_elastic_arm_plant, add_observers, set_resting_start
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.world.truth import TRUTH

from conftest import ROOT


def test_stiffness_for_class():
    np.testing.assert_allclose(stiffness_for_class([10.0, 4.0], dangerous=True), [3.0, 1.2])
    np.testing.assert_allclose(stiffness_for_class([10.0, 4.0], dangerous=False), [10.0, 4.0])


def _hold_force(elbow_stiffness, offset_deg=4.0):
    scenario = load_scenario(ROOT / "examples" / "scenarios" / "stiffness_probe_wood.yaml")
    builder = DiagramBuilder()
    parts = add_elastic_arm_plant(builder, scenario)
    arm, encoders, drive, truth = parts.arm, parts.encoders, parts.drive, parts.truth
    start = np.radians([30.0, 0.0, 0.0, 30.5])
    set_resting_start(parts, start)
    gravity_observer, _ = add_observers(builder, scenario, parts)
    desired = start - np.radians([0.0, 0.0, 0.0, 0.5 + offset_deg])
    controller = builder.AddSystem(
        JointImpedanceController(arm, inertia_kg_m2=0.05, hold_torque_nm=parts.model.torque_nm(start))
    )
    # Hold still while the observers tare (50 ms), then move the elbow's goal into the post.
    goal = PiecewisePolynomial.FirstOrderHold([0.0, 0.2, 1.2, 10.0], np.column_stack([start, start, desired, desired]))
    builder.Connect(builder.AddSystem(TrajectorySource(goal)).get_output_port(), controller.GetInputPort("desired_angles_rad"))
    stiffness = np.array([200.0, 200.0, 100.0, elbow_stiffness])
    builder.Connect(builder.AddSystem(ConstantVectorSource(stiffness)).get_output_port(), controller.GetInputPort("stiffness_nm_per_rad"))
    builder.Connect(builder.AddSystem(ConstantVectorSource([0.0])).get_output_port(), controller.GetInputPort("fault"))
    for port in ("external_torque_nm", "model_gravity_torque_nm"):
        builder.Connect(gravity_observer.GetOutputPort(port), controller.GetInputPort(port))
    builder.Connect(encoders.GetOutputPort("motor_angles_rad"), controller.GetInputPort("motor_angles_rad"))
    builder.Connect(encoders.GetOutputPort("motor_velocities_rad_per_s"), controller.GetInputPort("motor_velocities_rad_per_s"))
    builder.Connect(controller.GetOutputPort("motor_torque_command_nm"), drive.GetInputPort("motor_torque_command_nm"))
    logs = {
        "truth": LogVectorOutput(truth.GetOutputPort("truth"), builder, 0.01),
        "plant_state": LogVectorOutput(parts.plant.get_state_output_port(), builder, 0.01),
        "external": LogVectorOutput(gravity_observer.GetOutputPort("external_torque_nm"), builder, 0.01),
        "compliant": LogVectorOutput(controller.GetOutputPort("compliant_angles_rad"), builder, 0.01),
    }
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.SetRandomContext(context, RandomGenerator(0))
    simulator.AdvanceTo(4.0)
    last = {k: v.FindLog(context).data()[:, -20:].mean(axis=1) for k, v in logs.items()}
    last["link"] = last["plant_state"][arm.link_q]
    return last, desired


@pytest.mark.parametrize("elbow_stiffness", [2.0, 4.0])
def test_impedance_holds_k_times_deflection(elbow_stiffness):
    """Eq. (10) at rest, against the plant: the true elbow torque of the post's force, J^T F at
    the true centre of pressure, over the link's true deflection from the desired angle is the
    impedance K in series with the motor loop (300 Nm/rad) and the spring (106 Nm/rad):
    1 / (1/K + 1/300 + 1/106) = 1.954 Nm/rad for K = 2, 3.819 for K = 4; within 3 %."""
    last, desired = _hold_force(elbow_stiffness)
    model = ArmModel("tsetserukou")
    link = last["link"]
    elbow, tip = model.forearm_line_m(link)
    axis = (tip - elbow) / np.linalg.norm(tip - elbow)
    centre = last["truth"][TRUTH["centre_of_pressure_W"]]
    _, J = model.forearm_point_jacobian(link, float((centre - elbow) @ axis))
    true_elbow_torque = float(J[:, 3] @ last["truth"][TRUTH["force_W"]])
    deflection = link[3] - desired[3]  # the post holds the forearm back from its goal
    assert 0.0 < deflection < np.radians(4.5)
    series = 1.0 / (1.0 / elbow_stiffness + 1.0 / 300.0 + 1.0 / 106.0)
    assert abs(true_elbow_torque) == pytest.approx(series * deflection, rel=0.03)
    # The observer's elbow torque is that torque, within 5 % (the sensor's noise and non-linearity).
    assert last["external"][3] == pytest.approx(abs(true_elbow_torque), rel=0.05)


def test_the_controller_s_c_plus_plus_update_gives_its_plain_step():
    """The JointImpedanceController (a discrete SymbolicVectorSystem) against
    `joint_impedance_step`, sample by sample over 200 samples: the first (t = 0, only theta_c
    moves), a stiffness blend with external torques, then a fault from sample 150 on (the motors
    held where they were); both outputs within 1e-12 at every sample."""
    from test_observers import _step_system_through

    from tactile_drake.arms.elastic import elastic_arm
    from tactile_drake.arms.parse import arm_model_plant
    from tactile_drake.control.joint_impedance_controller import joint_impedance_step

    plant, instance = arm_model_plant("tsetserukou")
    arm = elastic_arm(plant, instance)
    n, T, inertia = arm.num_joints, 0.001, [0.05, 0.05, 0.02, 0.02]
    hold = np.array([1.2, -0.3, 0.4, 0.8])
    controller = JointImpedanceController(arm, inertia, hold, period_s=T)
    rng = np.random.default_rng(9)
    inputs = []
    for k in range(200):
        blend = min(1.0, k / 100.0)
        inputs.append({
            "desired_angles_rad": np.array([0.5, 0.1, -0.2, 0.9]) + 1e-3 * k,
            "stiffness_nm_per_rad": np.array([200.0, 200.0, 100.0, 4.0]) * (1.0 - 0.7 * blend),
            "external_torque_nm": 0.3 * rng.standard_normal(n),
            "model_gravity_torque_nm": hold + 0.01 * rng.standard_normal(n),
            "motor_angles_rad": np.array([0.5, 0.1, -0.2, 0.9]) + 0.01 * rng.standard_normal(n),
            "motor_velocities_rad_per_s": 0.1 * rng.standard_normal(n),
            "fault": np.array([float(k >= 150)]),
        })
    got = _step_system_through(controller, inputs, T)
    x = dict(deflection=np.zeros(n), rate=np.zeros(n), compliant=np.zeros(n), command=hold, hold=np.zeros(n), holding=np.zeros(1))
    gains = arm.description.default_gains
    for k, (values, out) in enumerate(zip(inputs, got)):
        x = joint_impedance_step(x, values, k * T, inertia, arm.params.spring_stiffness_nm_per_rad, gains, T)
        np.testing.assert_allclose(out["motor_torque_command_nm"], x["command"], rtol=0, atol=1e-12, err_msg=f"sample {k}")
        np.testing.assert_allclose(out["compliant_angles_rad"], x["compliant"], rtol=0, atol=1e-12, err_msg=f"sample {k}")
    np.testing.assert_array_equal(x["hold"], inputs[150]["motor_angles_rad"])  # held where the fault found them
