"""The hand-worked strike (tactile_drake.world.impact) against closed forms and hand numbers, and
the probe's force sensor's reading and filter (tactile_drake.hardware.probe_force_sensor) against
their plain math."""

import numpy as np
import pytest
from scipy.signal import butter, lfilter

from tactile_drake.hardware.force_torque_sensor import quantized_reading
from tactile_drake.hardware.probe_force_sensor import GAMMA_130_10, butterworth_state_space, held_output_form
from tactile_drake.world.impact import (
    dashpot_for_restitution,
    effective_modulus_pa,
    filtered_peak_n,
    foundation_force_n,
    foundation_peak,
    hertz_force_n,
    hertz_peak,
    strike_with_dashpot,
)


def test_effective_modulus_hand_worked():
    """Acrylic (3.1 GPa, 0.37) on beech across its grain (0.6902 GPa, 0.40): 1 / E* = 0.8631 /
    3.1e9 + 0.84 / 0.6902e9 = 2.784e-10 + 1.2170e-9, E* = 0.6687 GPa."""
    assert effective_modulus_pa(3.1e9, 0.37, 0.058 * 11.9e9, 0.40) == pytest.approx(0.6687e9, rel=1e-3)


@pytest.mark.parametrize("name", ["hertz", "foundation"])
def test_the_strike_reaches_the_closed_forms_peak(name):
    """4.169 kg at 0.0982 m/s on a 30 mm sphere, E* 0.6687 GPa: Hertz, delta_max = (15 m v^2 / (16
    E* sqrt(R)))^0.4 = 160 um and 313.5 N; the foundation (G = E* / 0.05 m), delta_max = (3 m v^2 /
    (2 pi G R))^(1/3) = 363 um and 166.1 N. The integrated strike peaks there, and bounces off at
    the speed it came (the impulse 2 m v)."""
    m, v, E, R = 4.169, 0.0982, 0.6687e9, 0.03
    G = E / 0.05
    peak, law = (hertz_peak(m, v, E, R), lambda d: hertz_force_n(d, E, R)) if name == "hertz" else (foundation_peak(m, v, G, R), lambda d: foundation_force_n(d, G, R))
    expected = {"hertz": (160.3e-6, 313.5), "foundation": (363.0e-6, 166.1)}[name]
    assert peak[0] == pytest.approx(expected[0], rel=2e-3)
    assert peak[1] == pytest.approx(expected[1], rel=2e-3)
    t, force, restitution = strike_with_dashpot(m, v, law, 0.0)
    assert force.max() == pytest.approx(peak[1], rel=1e-3)
    assert np.trapezoid(force, t) == pytest.approx(2 * m * v, rel=1e-3)
    assert restitution == pytest.approx(1.0, abs=1e-3)


def test_a_dashpot_gives_the_asked_restitution_and_the_filter_lowers_the_peak():
    """On the foundation law: the dashpot found for a restitution of 0.5 rebounds at 0.5 of the
    strike's speed, its impulse (1 + e) m v; through the sensor's 100 Hz filter, sampled at 1 kHz,
    a strike of about 10 ms shows under its own peak."""
    m, v, law = 4.169, 0.0982, lambda d: foundation_force_n(d, 0.6687e9 / 0.05, 0.03)
    dashpot = dashpot_for_restitution(m, v, law, 0.5, 1e-5)
    t, force, restitution = strike_with_dashpot(m, v, law, dashpot, 1e-5)
    assert restitution == pytest.approx(0.5, abs=1e-3)
    assert np.trapezoid(force, t) == pytest.approx(1.5 * m * v, rel=2e-3)
    assert 0.5 * force.max() < filtered_peak_n(t, force, 0.001, 100.0) < force.max()


def test_the_readings_quantisation_and_range_hand_worked():
    """Steps of 1/40 N (x, y) and 1/20 N (z), ranges 130 and 400 N: 0.013 N reads 0.025, -0.04
    reads -0.05, 500 N on z reads its 400 N."""
    assert quantized_reading([0.013, -0.04, 500.0], GAMMA_130_10.resolution_n, GAMMA_130_10.range_n) == pytest.approx([0.025, -0.05, 400.0])


def test_the_sensors_filter_matches_scipys():
    """The discrete Butterworth's state space equals scipy's filter of the same design to 1e-12 on
    random forces; its held form gives the same samples after each update."""
    rng = np.random.default_rng(0)
    A, B, C, D = butterworth_state_space(100.0, 0.001, 1)
    u = rng.standard_normal(300)
    x, y = np.zeros(A.shape[0]), []
    for uk in u:
        y.append((C @ x + D[:, 0] * uk).item())
        x = A @ x + B[:, 0] * uk
    assert np.max(np.abs(np.array(y) - lfilter(*butter(2, 100.0, fs=1000.0), u))) < 1e-12
    # Held in its state, the filtered sample k is the output after the k-th update.
    A, B, C, D = held_output_form(A, B, C, D)
    z, held = np.zeros(A.shape[0]), []
    for uk in u:
        z = A @ z + B[:, 0] * uk
        held.append((C @ z).item())
    assert np.max(np.abs(np.array(held) - np.array(y))) < 1e-12


def test_the_hard_block_scenario_carries_the_cited_materials_pair():
    """wam_probing_hard_block.yaml's block modulus is E* of the cited acrylic and beech
    (runs/hard_block_study.py): 0.669 GPa, to three digits."""
    from conftest import ROOT

    from tactile_drake.runs.hard_block_study import pair_modulus_pa
    from tactile_drake.tasks.scenario_file import load_scenario

    block = load_scenario(ROOT / "examples" / "scenarios" / "wam_probing_hard_block.yaml").objects[0]
    assert block.material.youngs_modulus_pa == pytest.approx(pair_modulus_pa(), rel=1e-3)
