"""Joint encoders of an elastic-joint arm: quantised angles and their backward-difference rates."""

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.arms.elastic import ElasticArm
from tactile_drake.hardware.encoder_hold import SampledEncoders, add_sampled_readings, build_sampled_encoders


def elastic_joint_encoders(arm: ElasticArm, period_s: float = 0.001, start_positions=None) -> SampledEncoders:
    """Incremental encoders on the motor side of every joint (and absolute ones on the link side
    where the arm has them), sampled every `period_s`: the angles quantised
    (`sensor_model.quantize`), the rates the backward difference of successive readings. The
    outputs hold between samples: a reader at a sample sees the one before, and at the start the
    reading of the plant's start state (`start_positions`, the plant's q; zeros if None:
    `SampledEncoders.set_start_positions` sets it), with a rate of 0. Drake's C++ systems.

    Input ports:
        plant_state: the plant's [q; v] (rad, rad/s).
    Output ports:
        motor_angles_rad: quantised motor-side angles, link-side units (after the gear).
        motor_velocities_rad_per_s: backward difference of successive readings.
        link_angles_rad: only where the arm has link-side encoders.
    """
    p = arm.params
    channels = [(arm.motor_q, p.motor_encoder_resolution_rad)]
    if p.link_encoder_resolution_rad is not None:
        channels.append((arm.link_q, p.link_encoder_resolution_rad))
    builder = DiagramBuilder()
    holds, rates = add_sampled_readings(builder, arm.num_positions + arm.num_velocities, channels, period_s, lambda r, now, held: (now - held) / period_s)
    builder.ExportOutput(holds[0][0].get_output_port(), "motor_angles_rad")
    builder.ExportOutput(rates.get_output_port(), "motor_velocities_rad_per_s")
    if len(holds) > 1:
        builder.ExportOutput(holds[1][0].get_output_port(), "link_angles_rad")
    return build_sampled_encoders(builder, holds, np.zeros(arm.num_positions) if start_positions is None else start_positions, "encoders")
