"""The stock stand-in of a task's diagram: the same plant (arm, objects, contact model, time
step, start state) with our systems replaced by stock C++ ones, driven so that the arm makes the
same motion and contacts as our run did. Its cost is the physics' own, the limit ours can approach
(`tactile-drake bench`)."""

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, LogVectorOutput, MatrixGain, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from tactile_drake.core.scenario import Scenario
from tactile_drake.core.station import add_elastic_plant
from tactile_drake.core.wam_station import add_wam_and_objects
from tactile_drake.hardware.torque_sensor import spring_force_matrix
from tactile_drake.tasks.extended_impedance import add_arm_and_wall

# The C++ PD that keeps a rigid arm's stand-in on our run's joint path, beside the logged
# torques it replays: N m/rad and N m s/rad, stable at a 1 ms step on both rigid arms.
RIGID_PATH_GAINS = (50.0, 2.0)


def stand_in(scenario: Scenario, station, log: dict, extra=None):
    """The stand-in diagram of `station` (built from `scenario`, whose run logged `log`).
    `extra(builder, plant)`, where given, adds systems of its own before the build (the bench's
    idle Python systems, `bench_floor.py`)."""
    default = station.plant.GetPositions(station.plant.CreateDefaultContext())
    if scenario.task == "minimum_impedance":
        return rigid_stand_in(lambda builder: _wam_plant(builder, scenario), default, log, "actuation_nm", extra)
    if scenario.task == "extended_impedance":
        return rigid_stand_in(lambda builder: _planar_plant(builder, scenario), default, log, "joint_torque_nm", extra)
    return stock_stand_in(scenario, default, log, extra)


def _wam_plant(builder, scenario: Scenario):
    """(plant, RigidArm) of the minimum-impedance task: the WAM and its objects, no stiction."""
    plant, _, arm, _ = add_wam_and_objects(builder, scenario.plant_config, scenario.objects, scenario.contact_resolution_scale)
    return plant, arm


def _planar_plant(builder, scenario: Scenario):
    """(plant, RigidArm) of the extended-impedance task: the planar arm and its wall."""
    plant, _, arm = add_arm_and_wall(builder, scenario)
    return plant, arm


def _path_follower(builder, plant, instance, log: dict, torque_key: str, select, gains):
    """Drives `instance`'s actuation with the logged torques (held) plus a C++ PD (MatrixGains
    and an Adder, `gains` = [K_p, K_d]) on the logged path of the states that `select` picks from
    the plant state, and logs the plant state as our runs do."""
    t = log["time_s"]
    commands = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(t, log[torque_key].T)))
    path = builder.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(t, (select @ log["plant_state"].T))))
    feedback = builder.AddSystem(MatrixGain(-gains @ select))
    feedforward = builder.AddSystem(MatrixGain(gains))
    total = builder.AddSystem(Adder(3, gains.shape[0]))
    builder.Connect(plant.get_state_output_port(), feedback.get_input_port())
    builder.Connect(path.get_output_port(), feedforward.get_input_port())
    builder.Connect(commands.get_output_port(), total.get_input_port(0))
    builder.Connect(feedback.get_output_port(), total.get_input_port(1))
    builder.Connect(feedforward.get_output_port(), total.get_input_port(2))
    builder.Connect(total.get_output_port(), plant.get_actuation_input_port(instance))
    LogVectorOutput(plant.get_state_output_port(), builder, float(t[1] - t[0]) if len(t) > 1 else 0.001)


def rigid_stand_in(add_plant, default_positions, log: dict, torque_key: str, extra=None):
    """A rigid arm's stand-in: the plant `add_plant(builder)` returns as (plant, RigidArm), its
    actuators driven by the torques our run logged under `torque_key` and kept on our run's
    joint path by a C++ PD (`RIGID_PATH_GAINS`)."""
    builder = DiagramBuilder()
    plant, arm = add_plant(builder)
    plant.SetDefaultPositions(default_positions)
    instance = arm.model_instance
    nq, nv = plant.num_positions(), plant.num_velocities()
    joints = [plant.get_joint_actuator(index).joint() for index in plant.GetJointActuatorIndices(instance)]
    select = np.zeros((2 * len(joints), nq + nv))
    for row, joint in enumerate(joints):
        select[row, joint.position_start()] = 1.0
        select[len(joints) + row, nq + joint.velocity_start()] = 1.0
    kp, kd, n = *RIGID_PATH_GAINS, len(joints)
    gains = np.hstack([kp * np.eye(n), kd * np.eye(n)])
    _path_follower(builder, plant, instance, log, torque_key, select, gains)
    if extra is not None:
        extra(builder, plant)
    return builder.Build()


def stock_stand_in(scenario: Scenario, default_positions, log: dict, extra=None):
    """The elastic arm's stand-in: the same plant (arm, objects, contact model, time step, start
    state) driven by stock C++ systems only: the spring members as a MatrixGain on the plant
    state, and the motors by the commands our run logged plus a C++ PD on the motor angles it
    went through (with the arm's own motor-loop gains), so that the arm makes the same motion and
    contacts."""
    builder = DiagramBuilder()
    plant, _, arm, _ = add_elastic_plant(builder, scenario)
    instance = arm.model_instance
    plant.SetDefaultPositions(default_positions)
    nq, nv, n = arm.num_positions, arm.num_velocities, arm.num_joints
    spring = builder.AddSystem(MatrixGain(spring_force_matrix(arm)))
    builder.Connect(plant.get_state_output_port(), spring.get_input_port())
    builder.Connect(spring.get_output_port(), plant.get_applied_generalized_force_input_port())
    gains = arm.description.default_gains
    K = np.hstack([np.diag(gains.motor_stiffness_nm_per_rad), np.diag(gains.motor_damping_nm_s_per_rad)])
    select = np.zeros((2 * n, nq + nv))
    select[np.arange(n), arm.motor_q] = 1.0
    select[n + np.arange(n), nq + arm.motor_v] = 1.0
    _path_follower(builder, plant, instance, log, "motor_command_nm", select, K)
    if extra is not None:
        extra(builder, plant)
    return builder.Build()
