"""The optical torque sensor's reading as plain functions (seed 000, section II).

reading = quantise(f(saturate(tau)) + noise),   f(tau) = tau + nonlinearity(tau)

The seed's sensors have ranges of +/-12.5, 10.5, 4.5 and 4.5 Nm and a non-linearity of 2.5 % of full
scale, "the maximum deviated value from the best-fit line". The deviation here is the fixed smooth
quintic d(x) = A (x^5 - 5x^3/7), x = tau / FS, which is orthogonal to 1 and x on [-1, 1], so the
best-fit line of reading against load is the identity, and max |d| = 2A/7 (at the ends) =
fraction * FS. It is flat at zero load (d'(0) = 0; a cubic would put a 3.75 % gain error there),
as a spring member's deviation grows toward its travel's ends.
Saturation acts on the load: beyond +/-FS the spring member's travel (or the photo-interrupter's
output) ends, so the reading stays at f(+/-FS).
"""

import dataclasses

import numpy as np
from pydrake import symbolic


@dataclasses.dataclass(frozen=True)
class TorqueSensorModel:
    """How one set of torque sensors reads; every array has one entry per joint."""

    full_scale_nm: np.ndarray  # +/- range; the reading saturates there
    nonlinearity_fraction: float = 0.025  # max deviation from the best-fit line / full scale
    noise_fraction: float = 0.0005  # standard deviation of white noise / full scale
    quantization_bits: int = 12  # ADC bits over the full range [-FS, FS]; 0 = no quantisation
    saturate: bool = True

    def resolution_nm(self) -> np.ndarray:
        if self.quantization_bits <= 0:
            return np.zeros_like(self.full_scale_nm)
        return 2.0 * self.full_scale_nm / 2**self.quantization_bits


def nonlinearity_nm(torque_nm, full_scale_nm, fraction):
    """The fixed deviation of the reading from the best-fit line: A (x^5 - 5 x^3 / 7) with
    A = 3.5 FS f, so that |d(+/-FS)| = f FS."""
    x = np.asarray(torque_nm) / full_scale_nm
    return (3.5 * fraction * full_scale_nm) * (x**5 - (5.0 / 7.0) * x**3)


def quantize(value, resolution):
    """Rounds to the nearest multiple of `resolution` (elementwise; 0 leaves a value as it is)."""
    value = np.asarray(value, dtype=float)
    resolution = np.asarray(resolution, dtype=float)
    if (resolution > 0).all():  # the sensors' and the encoders' case, at 1 kHz
        return np.round(value / resolution) * resolution
    resolution = np.broadcast_to(resolution, value.shape)
    safe = np.where(resolution > 0, resolution, 1.0)
    return np.where(resolution > 0, np.round(value / safe) * safe, value)


def sensor_reading_nm(model: TorqueSensorModel, torque_nm, standard_normal):
    """The reading of sensors carrying `torque_nm`, with `standard_normal` samples for the noise."""
    fs = model.full_scale_nm
    load = np.clip(torque_nm, -fs, fs) if model.saturate else np.asarray(torque_nm, dtype=float)
    reading = (
        load
        + nonlinearity_nm(load, fs, model.nonlinearity_fraction)
        + model.noise_fraction * fs * np.asarray(standard_normal)
    )
    return quantize(reading, model.resolution_nm())


def sensor_reading_expressions(model: TorqueSensorModel, torque, standard_normal) -> list:
    """`sensor_reading_nm` as symbolic expressions (pydrake.symbolic), one per joint, of the
    symbols `torque` (N m) and `standard_normal`: the same operations on the same constants, for
    a SymbolicVectorSystem (`torque_sensor.torque_sensor`) to evaluate in C++. Drake orders a
    sum's terms its own way, so a reading may differ from `sensor_reading_nm`'s in its last bit
    before quantisation; the rounding is numpy's, ties to even."""
    fs_all = np.asarray(model.full_scale_nm, dtype=float)
    sigma_all = model.noise_fraction * fs_all
    resolution_all = model.resolution_nm()
    readings = []
    for tau, n, fs, sigma, resolution in zip(torque, standard_normal, fs_all, sigma_all, resolution_all):
        fs, sigma, resolution = float(fs), float(sigma), float(resolution)
        load = symbolic.min(symbolic.max(tau, -fs), fs) if model.saturate else symbolic.Expression(tau)
        x = load / fs  # nonlinearity_nm's arithmetic, without numpy's arrays of objects
        deviation = (3.5 * model.nonlinearity_fraction * fs) * (x**5 - (5.0 / 7.0) * x**3)
        reading = load + deviation + sigma * n
        readings.append(round_half_even(reading / resolution) * resolution if resolution > 0 else reading)
    return readings


def round_half_even(y):
    """numpy.round of a symbolic expression, bit for bit: the nearest integer, a tie to the even
    one. floor(y + 0.5) would round ties up, and just below a half it would round y + 0.5 up
    before the floor; y - floor(y) is exact, so the comparisons with 0.5 are too."""
    r = symbolic.floor(y)
    fraction = y - r
    odd = r - 2.0 * symbolic.floor(r / 2.0)
    return symbolic.if_then_else(fraction > 0.5, r + 1.0, symbolic.if_then_else(fraction < 0.5, r, r + odd))


def quantized_expressions(values, resolution: float) -> list:
    """`quantize` of symbolic `values` to `resolution` (0 leaves them as they are),
    numpy's rounding bit for bit (`round_half_even`)."""
    resolution = float(resolution)
    return [round_half_even(v / resolution) * resolution if resolution > 0 else v + 0.0 for v in values]


@dataclasses.dataclass(frozen=True)
class Calibration:
    gain: float  # reading per newton-metre of load, from the best-fit line
    offset_nm: float
    nonlinearity_fraction_of_full_scale: float  # max |residual| from the best-fit line / FS


def calibrate_from_weights(load_nm, mean_reading_nm, full_scale_nm) -> Calibration:
    """Least-squares line of reading against known load (reference weights on a lever arm), as the
    seed calibrates its sensors, and the non-linearity as the largest deviation from that line."""
    load = np.asarray(load_nm, dtype=float)
    reading = np.asarray(mean_reading_nm, dtype=float)
    gain, offset = np.polyfit(load, reading, 1)
    residual = reading - (gain * load + offset)
    return Calibration(float(gain), float(offset), float(np.max(np.abs(residual)) / full_scale_nm))


def weights_on_lever_readings(
    model: TorqueSensorModel,
    joint: int,
    lever_m: float = 0.2,
    num_weights: int = 81,
    samples_per_weight: int = 200,
    seed: int = 0,
) -> tuple:
    """The seed's calibration of one sensor on the bench: reference weights hung on a lever arm.

    Weights from -FS to +FS in `num_weights` steps (a negative weight hangs on the other side of
    the lever) load the sensor with m g lever; each load's reading is the mean of
    `samples_per_weight` noisy, quantised readings. Returns (loads, mean readings), N m."""
    g = 9.81
    fs = model.full_scale_nm[joint]
    masses_kg = np.linspace(-fs, fs, num_weights) / (g * lever_m)
    load = masses_kg * g * lever_m
    rng = np.random.default_rng(seed)
    n = len(model.full_scale_nm)
    # Every sample of every weight at once, the noise drawn in the same order as one at a time.
    torque = np.zeros((num_weights * samples_per_weight, n))
    torque[:, joint] = np.repeat(load, samples_per_weight)
    samples = sensor_reading_nm(model, torque, rng.standard_normal(torque.shape))
    return load, samples[:, joint].reshape(num_weights, samples_per_weight).mean(axis=1)


def weights_on_lever_calibration(model: TorqueSensorModel, joint: int, **bench) -> Calibration:
    """The seed's calibration of one sensor (`weights_on_lever_readings`): the best-fit line of
    reading against load and the largest deviation from it. With fewer weights the discrete
    best-fit line bends toward the ends and the figure comes out lower: 2.14 % FS with 21
    weights, 2.40 % with 81."""
    load, readings = weights_on_lever_readings(model, joint, **bench)
    return calibrate_from_weights(load, readings, model.full_scale_nm[joint])


# The calibration curve's degree: the deviation is smooth across the range (a spring member's),
# and a degree-7 polynomial of load against reading follows it within 0.02 % of full scale
# (tests/test_sensor_model.py), under the noise of one reading (0.05 %).
CALIBRATION_CURVE_DEGREE = 7


def calibration_curve(model: TorqueSensorModel, joint: int, degree: int = CALIBRATION_CURVE_DEGREE, **bench) -> np.ndarray:
    """The load as a polynomial of the reading, least squares through the bench calibration's
    points (`weights_on_lever_readings`): what the seed's calibration measures beside the line
    it reports. Applied to a reading, it takes out the sensor's fixed non-linearity as the bench
    saw it; the noise and quantisation of one reading stay. Coefficients highest power first
    (numpy.polyval), in the reading scaled by full scale: load = FS p(reading / FS)."""
    load, readings = weights_on_lever_readings(model, joint, **bench)
    fs = float(model.full_scale_nm[joint])
    return np.polyfit(readings / fs, load / fs, degree)
