"""The minimum_impedance task's section of a scenario (`minimum_impedance:`, seed 001): its
fields with their units, and the checks the types alone do not make."""

import dataclasses
import typing

from tactile_drake.control.minimum_impedance_law import FRICTION_SOURCES, LAWS
from tactile_drake.core.scenario import Scenario, ScenarioError, check_lengths, check_one_of, check_positive


@dataclasses.dataclass
class MinimumImpedanceSpec:
    # sinusoid (seed 001 Fig. 3a) | quadrant (Fig. 3b) | probing (Figs. 5-6: down, up, step out).
    experiment: str = "sinusoid"
    # minimum_impedance (eq. 3.6) | inverse_dynamics (Drake's InverseDynamicsController on the
    # exact model) | joint_pd (joint PD with gravity compensation on the identified model).
    controller: str = "minimum_impedance"
    # The impedance's stiffness K and damping B (diagonal), N/m and N s/m.
    stiffness_n_per_m: float = 5.0
    damping_n_s_per_m: float = 1.5
    # The minimum impedance law: corrected (ours: the target's acceleration fed forward, the
    # friction on the desired rates J^-1 Xd_o) | printed (eq. 3.3/3.6 as the seed prints them: no
    # acceleration feed-forward, the friction D(qd) on the measured rates).
    law: str = "corrected"
    # Either choice of the law overridden (unset: the law's). Whether the law feeds the target's
    # acceleration forward (H J^-1 Xdd_o) ...
    acceleration_feedforward: typing.Optional[bool] = None
    # ... and the friction feed-forward's rates: desired (J^-1 Xd_o) | measured (the encoders') | none.
    friction_feedforward: typing.Optional[str] = None
    # The controller's model: identified (noise-free recordings) | identified_noisy | true.
    model: str = "identified"
    # The inverse_dynamics controller's natural frequency (critically damped), rad/s.
    natural_frequency_rad_per_s: float = 20.0
    # The joint_pd controller's gains per controlled joint (yaw, pitch, elbow), N m/rad, N m s/rad.
    joint_pd_stiffness_nm_per_rad: typing.List[float] = dataclasses.field(default_factory=lambda: [300.0, 300.0, 100.0])
    joint_pd_damping_nm_s_per_rad: typing.List[float] = dataclasses.field(default_factory=lambda: [30.0, 30.0, 10.0])
    # The sinusoid's period, s (the seed's 8; 4 runs it at twice the speed).
    sinusoid_period_s: float = 8.0
    # The quadrant's largest commanded speed, m/s (the seed's 0.1 pi, on the arc).
    quadrant_peak_speed_m_per_s: float = 0.3141592653589793
    # The probing's descent (and ascent) time, s: its peak speed is 1.875 x 0.10 m / down_s.
    probe_down_s: float = 1.0
    # The seed's raster: after this many cycles of radial steps the base joint advances by
    # probe_base_advance_rad and the next row steps back; 0 steps on out (no raster).
    probe_cycles_per_row: int = 0
    probe_base_advance_rad: float = 0.02
    # The plant's Coulomb friction with stiction (the seed's S); false leaves viscous only.
    stiction: bool = True


def check_minimum_impedance_spec(spec: MinimumImpedanceSpec, scenario: Scenario, num_joints: int) -> None:
    """What the types alone do not check of the minimum_impedance section; ScenarioError naming the key."""
    check_one_of(spec.experiment, "minimum_impedance.experiment", ("sinusoid", "quadrant", "probing"))
    check_one_of(spec.controller, "minimum_impedance.controller", ("minimum_impedance", "inverse_dynamics", "joint_pd"))
    check_one_of(spec.law, "minimum_impedance.law", tuple(LAWS))
    if spec.friction_feedforward is not None:
        check_one_of(spec.friction_feedforward, "minimum_impedance.friction_feedforward", FRICTION_SOURCES)
    check_one_of(spec.model, "minimum_impedance.model", ("identified", "identified_noisy", "true"))
    check_positive(spec, "minimum_impedance", ("stiffness_n_per_m", "damping_n_s_per_m", "natural_frequency_rad_per_s", "probe_down_s", "sinusoid_period_s", "quadrant_peak_speed_m_per_s"))
    if spec.probe_cycles_per_row < 0:
        raise ScenarioError(f"minimum_impedance.probe_cycles_per_row: expected 0 (no raster) or more, got {spec.probe_cycles_per_row}")
    check_lengths(spec, "minimum_impedance", ("joint_pd_stiffness_nm_per_rad", "joint_pd_damping_nm_s_per_rad"), 3)
