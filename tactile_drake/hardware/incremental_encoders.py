"""Incremental encoders of a rigid-joint arm: quantised angles and filtered backward-difference
rates."""

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.base.filters import low_pass_step
from tactile_drake.hardware.encoder_hold import SampledEncoders, add_sampled_readings, build_sampled_encoders


def rate_filter_gain(period_s: float, cutoff_hz: float) -> float:
    """The gain of the rates' first-order low-pass at `cutoff_hz` (a time constant of
    1 / (2 pi f)), discretised exactly at `period_s`."""
    return float(1.0 - np.exp(-2.0 * np.pi * cutoff_hz * period_s))


def filtered_rate_step(rate, angle_now, angle_before, period_s: float, cutoff_hz: float):
    """One sample of a first-order low-pass (cutoff `cutoff_hz`) on the backward difference of two
    angle readings."""
    return low_pass_step(rate, (angle_now - angle_before) / period_s, rate_filter_gain(period_s, cutoff_hz))


def incremental_encoders(num_positions: int, num_velocities: int, position_indices, resolution_rad: float,
                         period_s: float = 0.001, rate_cutoff_hz: float = 50.0, start_positions=None) -> SampledEncoders:
    """Incremental encoders on every joint of a rigid arm, sampled every `period_s`: the angle
    quantised to `resolution_rad` (`sensor_model.quantize`), the rate the backward difference of
    successive readings through a first-order low-pass at `rate_cutoff_hz`
    (`filtered_rate_step`). The outputs hold between samples: a reader at a sample sees the one
    before, and at the start the reading of the plant's start state (`start_positions`, the
    plant's q; zeros if None: `SampledEncoders.set_start_positions` sets it), with a rate of 0.
    Drake's C++ systems.

    Input ports:
        plant_state: the plant's [q; v] (rad, rad/s).
    Output ports:
        joint_angles_rad: the readings of the joints `position_indices` (rad).
        joint_velocities_rad_per_s: their filtered rates (rad/s).
    """
    gain = rate_filter_gain(period_s, rate_cutoff_hz)
    builder = DiagramBuilder()
    holds, rates = add_sampled_readings(builder, num_positions + num_velocities, [(position_indices, resolution_rad)], period_s, lambda r, now, held: low_pass_step(r, (now - held) / period_s, gain))
    builder.ExportOutput(holds[0][0].get_output_port(), "joint_angles_rad")
    builder.ExportOutput(rates.get_output_port(), "joint_velocities_rad_per_s")
    return build_sampled_encoders(builder, holds, np.zeros(num_positions) if start_positions is None else start_positions, "encoders")
