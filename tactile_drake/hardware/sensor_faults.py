"""What a sensor fault does to a reading, as plain functions of one sample.

Each fault acts from its start time `start_s` to the end of the run on one joint's channel: the
torque sensor's reading, or (encoder_stop) the motor encoder's angle. `held` is the faulty
channel's previous sample (what the sensor put out one period before), so that a stuck sensor
or a lost sample repeats it. The scenario's `faults:` section (`scenario.FaultSpec`) names them;
`sensor_fault_injector.py` applies them between the sensors and everything that reads them.

    stuck         tau(t) = tau(t_k-1) held from the last sample before the start
    zero          tau(t) = 0
    bias_drift    tau(t) = reading + rate (t - start)
    noise         tau(t) = quantise(reading + sqrt(factor^2 - 1) sigma w),  w ~ N(0, 1): the
                  total noise is `factor` times the rating sigma (the sensor's own is in reading)
    dropped       tau(t) = held with probability `drop_fraction`, else the reading
    saturation    tau(t) = sign(held) FS: the ADC's full-scale code, with the sign it had
    encoder_stop  theta_m(t) = held; the rate the encoder gives is 0
"""

import numpy as np

from tactile_drake.hardware.sensor_model import quantize

# The faults a scenario can inject (`faults:`, scenario.FaultSpec): on a joint's torque sensor,
# or (encoder_stop) on its motor encoder. A fault monitor's code is 1 + the index here, 0 none.
FAULT_KINDS = ("stuck", "zero", "bias_drift", "noise", "encoder_stop", "dropped", "saturation")
TORQUE_FAULTS = ("stuck", "zero", "bias_drift", "noise", "dropped", "saturation")
ENCODER_FAULTS = ("encoder_stop",)


def fault_code(kind: str | None) -> int:
    """The fault monitor's code of a kind: 1 + its index in FAULT_KINDS; 0 for None."""
    return 0 if kind is None else 1 + FAULT_KINDS.index(kind)


def fault_name(code: float) -> str | None:
    """The kind of a fault monitor's code, None for 0."""
    return None if int(code) == 0 else FAULT_KINDS[int(code) - 1]


def fault_active(start_s: float, time_s: float) -> bool:
    """Whether a fault that starts at `start_s` acts at `time_s` (a sample at the start does)."""
    return time_s >= start_s - 1e-9


def sample_index(time_s: float, period_s: float) -> int:
    """The sensor sample that `time_s` falls in (0 at the start)."""
    return int(np.floor(time_s / period_s + 1e-6))


def fault_random(seed: int, fault_index: int, sample: int) -> np.random.Generator:
    """A generator for one fault at one sample, from the scenario's seed: the same run draws the
    same noise and drops the same samples, whatever else evaluates the reading."""
    return np.random.default_rng((seed, fault_index, sample))


def drifted_nm(reading_nm: float, drift_rate_nm_per_s: float, start_s: float, time_s: float) -> float:
    """bias_drift: the reading plus a bias that has grown at `drift_rate_nm_per_s` since the start."""
    return reading_nm + drift_rate_nm_per_s * (time_s - start_s)


def noisier_nm(reading_nm: float, rated_noise_nm: float, factor: float, standard_normal: float, resolution_nm: float) -> float:
    """noise: the reading with noise added so that its total standard deviation is `factor`
    times the rated `rated_noise_nm` (the sensor's own noise is in the reading already),
    re-quantised to the ADC's `resolution_nm` (0 for none)."""
    extra = np.sqrt(factor**2 - 1.0) * rated_noise_nm * standard_normal
    return float(quantize(reading_nm + extra, resolution_nm))


def saturated_nm(held_nm: float, full_scale_nm: float) -> float:
    """saturation: the full-scale code, with the sign of the last reading (positive for zero)."""
    return full_scale_nm if held_nm >= 0 else -full_scale_nm


def dropped(drop_fraction: float, uniform: float) -> bool:
    """dropped: whether this sample is lost, for a uniform sample in [0, 1)."""
    return uniform < drop_fraction


def faulty_torque_nm(kind: str, reading_nm: float, held_nm: float, time_s: float, start_s: float, spec, sensor, rng_sample) -> float:
    """One torque sensor's reading under the fault `kind` once it has started.

    Args:
        reading_nm: the healthy reading now; held_nm: the channel's previous (faulty) sample.
        spec: the fault's FaultSpec (drift_rate_nm_per_s, noise_factor, drop_fraction).
        sensor: (full scale, rated noise standard deviation, ADC resolution) of this sensor, N m.
        rng_sample: () -> numpy Generator for this fault and sample (`fault_random`).
    """
    full_scale_nm, noise_nm, resolution_nm = sensor
    if kind == "stuck":
        return held_nm
    if kind == "zero":
        return 0.0
    if kind == "bias_drift":
        return drifted_nm(reading_nm, spec.drift_rate_nm_per_s, start_s, time_s)
    if kind == "noise":
        return noisier_nm(reading_nm, noise_nm, spec.noise_factor, rng_sample().standard_normal(), resolution_nm)
    if kind == "dropped":
        return held_nm if dropped(spec.drop_fraction, rng_sample().random()) else reading_nm
    if kind == "saturation":
        return saturated_nm(held_nm, full_scale_nm)
    raise ValueError(f"not a torque sensor fault: {kind!r}")
