"""The joint-torque sensors of a rigid-joint arm (the Franka Panda's kind): one on the link side
of each drive, reading the torque the drive puts through to its link."""

from pydrake.common import RandomDistribution
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Multiplexer, RandomSource

from tactile_drake.hardware.hardware_diagram import HardwareDiagram, hardware_diagram
from tactile_drake.hardware.sensor_model import TorqueSensorModel
from tactile_drake.hardware.torque_sensor import sensor_reading_system


def joint_torque_sensors(model: TorqueSensorModel, period_s: float) -> HardwareDiagram:
    """The sensors rated `model` (non-linearity, noise drawn every `period_s`, saturation,
    quantisation: `sensor_reading_system`), as a Diagram of Drake's C++ systems named
    "joint_torque_sensors".

    What they read is the torque the plant applied to each joint over its last step (its net
    actuation, a sampled output): the torque a link-side sensor measures. Not the drives' command
    computed anew at a sample, which the plant's step (an unrestricted update, done before the
    discrete ones) has already moved on from: in free motion at 1 rad/s the two differ by
    K_p v h, 0.6 N m at the Panda's first joints.

    Input ports:
        applied_torque_nm: the torque the plant applied to each joint (N m).
    Output ports:
        measured_torque_nm: the sensors' readings, N m, one per joint.
    """
    n = len(model.full_scale_nm)
    builder = DiagramBuilder()
    sensor_in = builder.AddNamedSystem("reading_input", Multiplexer([n, n]))
    noise = builder.AddNamedSystem("noise", RandomSource(RandomDistribution.kGaussian, n, period_s))
    reading = builder.AddNamedSystem("reading", sensor_reading_system(model))
    builder.Connect(noise.get_output_port(), sensor_in.get_input_port(1))
    builder.Connect(sensor_in.get_output_port(), reading.get_input_port())
    builder.ExportInput(sensor_in.get_input_port(0), "applied_torque_nm")
    builder.ExportOutput(reading.get_output_port(), "measured_torque_nm")
    return hardware_diagram(builder, "joint_torque_sensors")
