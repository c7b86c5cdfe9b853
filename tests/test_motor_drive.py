"""The motor drive's Drake systems against its plain math."""

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arms.elastic import elastic_arm
from tactile_drake.arms.parse import add_arm
from tactile_drake.hardware.friction import coulomb_friction_nm
from tactile_drake.hardware.motor_drive import motor_drive


@pytest.fixture(scope="module")
def arm():
    plant = MultibodyPlant(0.0)
    instance = add_arm(plant)
    plant.Finalize()
    return elastic_arm(plant, instance)


def test_the_motor_drive_s_drake_systems_give_the_plain_math(arm):
    """The motor_drive Diagram (a Saturation and a SymbolicVectorSystem, evaluated in C++): the
    command clipped at the motor's limit, exactly; the smoothed Coulomb friction
    (`coulomb_friction_nm`) on the motor joints' rates within 1e-12 N m, zero on the links; at
    rest, about the smoothing's rate, and far beyond it."""
    drive = motor_drive(arm)
    assert drive.get_name() == "motor_drive"
    assert [drive.get_input_port(i).get_name() for i in range(drive.num_input_ports())] == ["motor_torque_command_nm", "plant_state"]
    assert [drive.get_output_port(i).get_name() for i in range(drive.num_output_ports())] == ["actuation", "friction_generalized_force"]
    context = drive.CreateDefaultContext()
    p, n, nq = arm.params, arm.num_joints, arm.num_positions
    limit = p.motor_torque_limit_nm
    rng = np.random.default_rng(11)
    links = np.setdiff1d(np.arange(arm.num_velocities), arm.motor_v)
    for scale in (0.0, 1e-3, p.friction_velocity_rad_per_s, 1.0, 100.0):
        for _ in range(100):
            command = limit * rng.uniform(-2.0, 2.0, n)
            command[rng.integers(n)] = limit[0] * rng.choice([1.0, -1.0])  # at a rail
            x = rng.standard_normal(nq + arm.num_velocities)
            x[nq:] *= scale
            drive.GetInputPort("motor_torque_command_nm").FixValue(context, command)
            drive.GetInputPort("plant_state").FixValue(context, x)
            np.testing.assert_array_equal(drive.GetOutputPort("actuation").Eval(context), np.clip(command, -limit, limit))
            force = drive.GetOutputPort("friction_generalized_force").Eval(context)
            expected = coulomb_friction_nm(x[nq:][arm.motor_v], p.coulomb_friction_nm, p.friction_velocity_rad_per_s)
            np.testing.assert_allclose(force[arm.motor_v], expected, rtol=0, atol=1e-12)
            assert not force[links].any()
