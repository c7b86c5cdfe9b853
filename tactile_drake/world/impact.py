"""A hand-worked impact: a mass striking a contact law at a speed, as plain math, to hold the
simulated probe's strike on a hard block against (seed 001's "fast transient of about 20 N ...
due to the collision of the end effector with the block").

Two laws for a sphere of radius R pressed in by delta:
- Hertz (an elastic half-space), F = (4/3) E* sqrt(R) delta^1.5, with the pair's effective modulus
  1 / E* = (1 - nu_1^2) / E_1 + (1 - nu_2^2) / E_2 (`effective_modulus_pa`);
- Drake's hydroelastic law for a rigid sphere into a compliant object whose pressure rises as
  G d (G = E / depth, `contact_probe.shape_depth_m`): the pressure on the sphere's cap inside the
  object integrates to F = pi G R delta^2 (an elastic foundation, not Hertz).

Elastic, undamped and of one degree of freedom, the strike's peak follows from the energy:
(1/2) m v^2 = integral of F d delta. Hertz: delta_max = (15 m v^2 / (16 E* sqrt(R)))^(2/5);
the foundation: delta_max = (3 m v^2 / (2 pi G R))^(1/3). What a sensor shows is the force
through its filter (`filtered_peak_n`), which for a strike of a few milliseconds is far below
the force's own peak.
"""

import numpy as np
from scipy.signal import butter, lfilter


def effective_modulus_pa(youngs_1_pa: float, poisson_1: float, youngs_2_pa: float, poisson_2: float) -> float:
    """E* of two elastic bodies in contact (Hertz): 1 / E* = (1 - nu_1^2) / E_1 + (1 - nu_2^2) / E_2."""
    return 1.0 / ((1.0 - poisson_1**2) / youngs_1_pa + (1.0 - poisson_2**2) / youngs_2_pa)


def hertz_force_n(delta_m, effective_modulus: float, radius_m: float):
    """F = (4/3) E* sqrt(R) delta^1.5 (0 out of contact)."""
    return 4.0 / 3.0 * effective_modulus * np.sqrt(radius_m) * np.maximum(delta_m, 0.0) ** 1.5


def foundation_force_n(delta_m, pressure_gradient_pa_per_m: float, radius_m: float):
    """F = pi G R delta^2: a rigid sphere into a hydroelastic object of pressure gradient G."""
    return np.pi * pressure_gradient_pa_per_m * radius_m * np.maximum(delta_m, 0.0) ** 2


def hertz_peak(mass_kg: float, speed_m_per_s: float, effective_modulus: float, radius_m: float):
    """(delta_max m, F_max N) of an undamped strike on the Hertz law."""
    delta = (15.0 * mass_kg * speed_m_per_s**2 / (16.0 * effective_modulus * np.sqrt(radius_m))) ** 0.4
    return float(delta), float(hertz_force_n(delta, effective_modulus, radius_m))


def foundation_peak(mass_kg: float, speed_m_per_s: float, pressure_gradient_pa_per_m: float, radius_m: float):
    """(delta_max m, F_max N) of an undamped strike on the foundation law."""
    delta = (3.0 * mass_kg * speed_m_per_s**2 / (2.0 * np.pi * pressure_gradient_pa_per_m * radius_m)) ** (1.0 / 3.0)
    return float(delta), float(foundation_force_n(delta, pressure_gradient_pa_per_m, radius_m))


def filtered_peak_n(times_s, force_n, sample_period_s: float, cutoff_hz: float, offset_s: float = 0.0) -> float:
    """The peak of `force_n` as a sensor sampling every `sample_period_s` (the touch `offset_s`
    after a sample) shows it through a 2nd-order Butterworth low-pass at `cutoff_hz`."""
    samples = np.arange(-offset_s, times_s[-1], sample_period_s)
    sampled = np.interp(samples, times_s, force_n, left=0.0, right=0.0)
    padded = np.concatenate([np.zeros(5), sampled, np.zeros(int(0.05 / sample_period_s))])
    return float(lfilter(*butter(2, cutoff_hz, fs=1.0 / sample_period_s), padded).max())


def strike_with_dashpot(mass_kg: float, speed_m_per_s: float, law, dashpot_n_s_per_m: float, step_s: float = 1e-6, duration_s: float = 0.05):
    """The force of a mass m striking `law` (force from indentation) at speed v, with a linear
    dashpot in parallel while in contact (the force never pulls; 0 for an elastic strike), and
    bouncing off, by semi-implicit Euler at `step_s`: (times s from the touch, forces N,
    restitution: the rebound speed over the strike's)."""
    n = int(round(duration_s / step_s))
    delta, rate, rebound = 0.0, float(speed_m_per_s), None
    force = np.zeros(n)
    for k in range(n):
        force[k] = max(law(delta) + dashpot_n_s_per_m * rate, 0.0) if delta > 0 else 0.0
        rate -= step_s * force[k] / mass_kg
        delta += step_s * rate
        if delta <= 0 and rate < 0 and rebound is None and k > 0:
            rebound = -rate
    return np.arange(n) * step_s, force, (rebound or 0.0) / speed_m_per_s


def dashpot_for_restitution(mass_kg: float, speed_m_per_s: float, law, restitution: float, step_s: float = 1e-6) -> float:
    """The dashpot (N s/m) whose strike (`strike_with_dashpot`) rebounds with `restitution`: by
    bisection on its log, the restitution falling as the dashpot grows."""
    lo, hi = 1e-3, 1e6
    for _ in range(50):
        mid = np.sqrt(lo * hi)
        if strike_with_dashpot(mass_kg, speed_m_per_s, law, mid, step_s, 0.05)[2] > restitution:
            lo = mid
        else:
            hi = mid
    return float(np.sqrt(lo * hi))
