"""Seed 001's probing as the paper ran it: the acrylic cap striking a hard wooden block, read by
the force sensor (`hardware.probe_force_sensor`), against a hand-worked strike
(`world.impact`), and over ten times the block's modulus either side. Part of
`examples/minimum_impedance.py`'s study (`minimum_impedance_study.run_study`).

The materials. The cap: acrylic (PMMA), E = 3.1 GPa, nu = 0.37 (Ashby, Materials Selection in
Mechanical Design, PMMA 2.2-3.8 GPa). The block: beech across its grain, E_T = 0.058 E_L with
E_L = 11.9 GPa (USDA Forest Products Laboratory, Wood Handbook FPL-GTR-190, 2010: American
beech, Tables 5-1 and 5-3), 0.69 GPa, nu about 0.4. The plant's cap is rigid, so the block
carries the pair's effective modulus E* (Hertz's combination: 0.669 GPa) as Drake's
hydroelastic modulus (`materials.modulus_material`).

The contact model, measured against the hand-worked strike. The cap's effective mass along the
strike, 4.17 kg (1 / n^T J M^-1 J^T n at the touch), at the log's 0.098 m/s:
- Hydroelastic: the law of a rigid sphere into the block's pressure field, F = pi G R delta^2,
  with the dashpot that gives the run's own restitution, through the sensor's filter: the study's
  `hand_worked_filtered_peak_n`. With the block's dissipation set to none (the arm's joints then
  leave a restitution of 0.67), that was 111.2 N against 110.0 N simulated with the cap's mesh at
  1 mm, 101.5 N at its shipped 6 mm: the contact patch at the peak is 4.6 mm across, smaller
  than a 6 mm facet, so the hard-block scenario refines the arm's meshes six times
  (contact_resolution_scale). The plant's step moves it by 8.5 %: 100.0 N at the shipped 1 ms,
  108.5 N at 0.25 ms, where SAP's discrete dissipation leaves a restitution of 0.60 against 0.49.
- Hertz (an elastic half-space, F = (4/3) E* sqrt(R) delta^1.5) is stiffer at this depth: its
  strike is shorter and its filtered peak higher (`hertz_filtered_peak_n`). Drake's
  hydroelastic field is an elastic foundation, not Hertz; matching Hertz's peak would take a
  modulus picked for this one strike.
- Point contact (Drake's linear penalty) was not run: its stiffness would be a free number.
"""

import copy

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from tactile_drake.arms.parse import arm_model_plant
from tactile_drake.arms.wam import CAP_RADIUS_M
from tactile_drake.hardware.probe_force_sensor import SEED_FILTER_HZ
from tactile_drake.tasks.minimum_impedance import tip_trajectory
from tactile_drake.core.scoring import true_force_n
from tactile_drake.world.contact_probe import shape_depth_m
from tactile_drake.world.impact import (
    dashpot_for_restitution,
    effective_modulus_pa,
    filtered_peak_n,
    foundation_force_n,
    hertz_force_n,
    strike_with_dashpot,
)
from tactile_drake.world.object_spec import CustomMaterial

ACRYLIC = (3.1e9, 0.37)  # Young's modulus Pa, Poisson's ratio
BEECH_ACROSS_GRAIN = (0.058 * 11.9e9, 0.40)
# The block's modulus over ten times either side of the pair's.
MODULUS_SCALES = (0.1, 0.316, 1.0, 3.16, 10.0)


def pair_modulus_pa() -> float:
    """E* of the acrylic cap on the beech block."""
    return effective_modulus_pa(*ACRYLIC, *BEECH_ACROSS_GRAIN)


def hard_block_runs(hard_block) -> dict:
    """The hard-block scenario with the block's modulus at each of MODULUS_SCALES times its own."""
    runs = {}
    for scale in MODULUS_SCALES:
        scenario = copy.deepcopy(hard_block)
        scenario.objects[0].material = CustomMaterial(youngs_modulus_pa=scale * hard_block.objects[0].material.youngs_modulus_pa)
        runs[f"hard_block_x{scale:g}"] = scenario
    return runs


def strike_of_run(log: dict):
    """(effective mass kg, speed m/s, the impact's impulse N s) of the run's first strike: the cap's
    effective mass along the world's vertical at the state before the touch (the plant's mass
    matrix and the cap's lowest point's Jacobian), its speed there (the true tip), and the true
    contact force integrated over the 30 ms from the touch (scores only)."""
    t, force = log["time_s"], true_force_n(log)
    touch = int(np.argmax(force > 0))
    plant, instance = arm_model_plant("wam")
    context = plant.CreateDefaultContext()
    plant.SetPositionsAndVelocities(context, log["plant_state"][touch - 1])
    cap = plant.GetBodyByName("wam_probe_cap", instance)
    X_WC = plant.EvalBodyPoseInWorld(context, cap)
    lowest_C = X_WC.inverse().multiply(X_WC.multiply([CAP_RADIUS_M, 0.0, 0.0]) - np.array([0.0, 0.0, CAP_RADIUS_M]))
    J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, cap.body_frame(), lowest_C, plant.world_frame(), plant.world_frame())
    up = np.array([0.0, 0.0, 1.0])
    mass = 1.0 / float(up @ J @ np.linalg.solve(plant.CalcMassMatrix(context), J.T @ up))
    speed = float(-np.gradient(tip_trajectory(log)[:, 2], t)[touch - 2])
    strike = (t >= t[touch - 1]) & (t <= t[touch] + 0.03)
    return mass, speed, float(np.trapezoid(force[strike], t[strike]))


def hand_worked_peaks(mass_kg, speed_m_per_s, restitution, modulus_pa, block_depth_m, period_s):
    """The filtered peaks (N) of the hand-worked strike at this restitution on the hydroelastic
    law (pi G R delta^2, G = E / depth) and on Hertz's."""
    G = modulus_pa / block_depth_m
    peaks = {}
    for name, law in (
        ("hand_worked_filtered_peak_n", lambda d: foundation_force_n(d, G, CAP_RADIUS_M)),
        ("hertz_filtered_peak_n", lambda d: hertz_force_n(d, modulus_pa, CAP_RADIUS_M)),
    ):
        dashpot = dashpot_for_restitution(mass_kg, speed_m_per_s, law, restitution, 1e-5)
        t, force, _ = strike_with_dashpot(mass_kg, speed_m_per_s, law, dashpot, 1e-5)
        peaks[name] = filtered_peak_n(t, force, period_s, SEED_FILTER_HZ)
    return peaks


def hard_block_figures(summaries: dict, results: dict, hard_block) -> dict:
    """The `hard_block` JSON: the impact peak on the hard block (the force sensor's filtered
    reading), by the block's modulus, the filter, and the strike against the hand-worked one."""
    block = hard_block.objects[0]
    modulus = block.material.youngs_modulus_pa
    mass, speed, impulse = strike_of_run(results["hard_block_x1"].log)
    restitution = impulse / (mass * speed) - 1.0
    figures = {
        "youngs_modulus_pa": modulus,
        "impact_peak_force_n": summaries["hard_block_x1"]["impact_peak_force_n"],
        "impact_peak_by_block_stiffness_n": {f"{scale * modulus:.4g}": summaries[f"hard_block_x{scale:g}"]["impact_peak_force_n"] for scale in MODULUS_SCALES},
        "sensor_filter_hz": SEED_FILTER_HZ,
        "strike_effective_mass_kg": mass,
        "strike_speed_m_per_s": speed,
        "strike_restitution": restitution,
    }
    figures.update(hand_worked_peaks(mass, speed, restitution, modulus, shape_depth_m(block.shape, block.size_m), hard_block.sensor.period_s))
    return figures


def plot_hard_block(plt, results: dict, figures: dict):
    """Fig. 5 on the hard block: the force sensor's filtered reading through the strike on the
    soft library wood and on the hard block (the block's modulus at a tenth, once and ten times),
    beside the hand-worked strike through the same filter; and the filtered peak against the
    block's modulus. Returns the figure."""
    from tactile_drake.tasks.minimum_impedance import filtered_force_n

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4))
    for name, label in (("probing_k25", "library wood (8.6 kN/m on the forearm)"), ("hard_block_x0.1", "E* / 10"), ("hard_block_x1", "hard wood, E* = 0.67 GPa"), ("hard_block_x10", "10 E*")):
        log = results[name].log
        t = log["time_s"]
        touch = t[int(np.argmax(true_force_n(log) > 0))]
        a.plot(1e3 * (t - touch), filtered_force_n(log), label=label)
    a.axhline(figures["hand_worked_filtered_peak_n"], color="k", ls=":", label="hand-worked strike's peak (hydroelastic law)")
    a.axhline(figures["hertz_filtered_peak_n"], color="0.5", ls=":", label="hand-worked, Hertz")
    a.set_xlim(-10, 100)
    a.set_xlabel("time from the touch (ms)")
    a.set_ylabel("force sensor, 100 Hz (N)")
    a.set_title("the strike on the block (Fig. 5's transient)")
    a.legend(fontsize=7)
    moduli = np.array([float(k) for k in figures["impact_peak_by_block_stiffness_n"]])
    b.loglog(moduli, list(figures["impact_peak_by_block_stiffness_n"].values()), "o-")
    b.axhline(20.0, color="k", ls="--", label="the seed's ~20 N")
    b.set_xlabel("block's modulus (Pa)")
    b.set_ylabel("impact peak, 100 Hz (N)")
    b.set_title("the impact peak against the block's modulus")
    b.legend(fontsize=8)
    return fig
