"""The extended_impedance task's section of a scenario (`extended_impedance:`, seed 002): its
fields with their units, and the checks the types alone do not make."""

import dataclasses
import typing

from tactile_drake.core.scenario import Scenario, ScenarioError, check_lengths, check_positive
from tactile_drake.world.wall_contact import HYDROELASTIC, POINT


@dataclasses.dataclass
class ExtendedImpedanceSpec:
    # The law: idic (eqs. 28-29, W = H) | general (eq. 23, full Lambda_E) | operational_space
    # (tip impedance only, no null-space control).
    controller: str = "idic"
    # The joint-space metric W of the null-space split: inertia (W = H) | identity (W = I).
    weighting: str = "inertia"
    # K_e, the wall's contact stiffness, N/m.
    contact_stiffness_n_per_m: float = 200000.0
    # Where the tip point (the tip sphere's centre) meets the wall's surface, x in metres.
    wall_x_m: float = 0.65
    # Sample period of the controller, the encoders and the wrist sensor, seconds (250 Hz).
    control_period_s: float = 0.004
    # Force scaling factor alpha (eq. 20), dimensionless.
    alpha: float = 0.8
    # B_d = this times I_2, N s/m.
    damping_n_s_per_m: float = 60.0
    # K_d = this times I_2, N/m.
    stiffness_n_per_m: float = 900.0
    # kappa in x_Nd' = kappa Lambda_N^-1 V^T grad m, kg m^2 per s per (m^2/rad) (rad/s of
    # self-motion per unit of Lambda_N^-1 V^T grad m).
    kappa: float = 100.0
    # beta_N, the null velocity gain (B_N = beta_N Lambda_N), 1/s.
    beta_n_per_s: float = 20.0
    # With controller: general, the desired tip inertia m_d of eq. 22 (M_Ed = diag(m_d I_2,
    # Lambda_N); the wrist sensor's force is then fed back), kg; unset: the arm's own (eq. 23).
    desired_tip_mass_kg: typing.Optional[float] = None
    # The controller's model error: the fraction by which each link's mass is off (one per link), base to tip
    # (+0.1: 10 % heavier; centre of mass and unit inertia kept). Empty: the model file's.
    model_mass_error: typing.List[float] = dataclasses.field(default_factory=list)
    # Centre of the circle, [x, y] metres.
    circle_center_m: typing.List[float] = dataclasses.field(default_factory=lambda: [0.45, 0.0])
    # Its radius, metres.
    circle_radius_m: float = 0.25
    # Where on the circle the turn starts and ends, degrees from +x (180: x(0) = (0.2, 0) m).
    start_angle_deg: float = 180.0
    # counterclockwise (seen from +z; from (0.2, 0) first towards -y) | clockwise.
    direction: str = "counterclockwise"
    # Duration of the turn (fifth-order time scaling), seconds.
    turn_duration_s: float = 6.0
    # Then a straight move (same scaling) to the dwell point over this long, seconds.
    move_duration_s: float = 1.5
    # The dwell point x_d, [x, y] metres, held to the end of the run.
    dwell_point_m: typing.List[float] = dataclasses.field(default_factory=lambda: [0.70, 0.0])
    # The steady force is the mean over this last part of the run, seconds.
    dwell_average_s: float = 1.0
    # The guess the initial configuration's manipulability climb starts from (one per joint: 3 on
    # planar3, 4 on planar4), degrees.
    initial_guess_deg: typing.List[float] = dataclasses.field(default_factory=lambda: [0.0, 120.0, 90.0])
    # The null-motion jump at impact is measured over this long after the first contact, seconds.
    impact_window_s: float = 0.1
    # Wrist sensor noise, standard deviation per axis: force in N, torque in N m.
    force_noise_n: float = 0.05
    torque_noise_nm: float = 0.0025
    # Encoder resolution (2^20 counts a turn) in rad and the drives' rate resolution in rad/s.
    angle_resolution_rad: float = 6.0e-6
    velocity_resolution_rad_per_s: float = 1.0e-4
    # Sample period of the logs, seconds (a multiple of plant_config.time_step resolves the impact).
    log_period_s: float = 0.0004


# The arms the task runs on: the planar redundant arms (r = 1 and r = 2 for the 2-D tip task).
PLANAR_ARMS = ("planar3", "planar4")

# The plant's contact model (plant_config.contact_model) and the wall it makes: point, the
# seed's linear spring f = K_e delta (no dissipation, no friction); hydroelastic, a compliant
# wall whose stiffness near 56 N is calibrated to K_e.
WALL_CONTACT_MODELS = {"point": POINT, "hydroelastic": HYDROELASTIC, "hydroelastic_with_fallback": HYDROELASTIC}


def wall_contact(scenario: Scenario) -> str:
    """The wall's contact (world.wall_contact's POINT or HYDROELASTIC) from the plant's contact model."""
    return WALL_CONTACT_MODELS[scenario.plant_config.contact_model]


def check_extended_impedance_spec(spec: ExtendedImpedanceSpec, scenario: Scenario, num_joints: int) -> None:
    """What the types alone do not check of the extended_impedance section, and the plant it
    needs; ScenarioError naming the key."""
    name = "extended_impedance"
    if scenario.arm not in PLANAR_ARMS:
        raise ScenarioError(f"arm: the extended_impedance task runs on {' | '.join(PLANAR_ARMS)}, not {scenario.arm}")
    choices = {
        "controller": ("idic", "general", "operational_space"),
        "weighting": ("inertia", "identity"),
        "direction": ("counterclockwise", "clockwise"),
    }
    for key, allowed in choices.items():
        if getattr(spec, key) not in allowed:
            raise ScenarioError(f"{name}.{key}: unknown value {getattr(spec, key)!r}; expected {' | '.join(allowed)}")
    if spec.controller == "idic" and spec.weighting != "inertia":
        raise ScenarioError(f"{name}.weighting: the idic holds for W = H only (inertia); use controller: general for W = I")
    check_lengths(spec, name, ("initial_guess_deg",), num_joints)
    if spec.model_mass_error:
        check_lengths(spec, name, ("model_mass_error",), num_joints)
        if min(spec.model_mass_error) <= -1.0:
            raise ScenarioError(f"{name}.model_mass_error: a link's mass must stay positive (each fraction over -1), got {spec.model_mass_error}")
    for key in ("circle_center_m", "dwell_point_m"):
        if len(getattr(spec, key)) != 2:
            raise ScenarioError(f"{name}.{key}: expected [x, y] in metres, got {getattr(spec, key)}")
    check_positive(spec, name, (
        "contact_stiffness_n_per_m", "control_period_s", "alpha", "damping_n_s_per_m", "stiffness_n_per_m",
        "circle_radius_m", "turn_duration_s", "move_duration_s", "dwell_average_s", "impact_window_s", "log_period_s",
    ))
    for key in ("kappa", "beta_n_per_s", "force_noise_n", "torque_noise_nm", "angle_resolution_rad", "velocity_resolution_rad_per_s"):
        if not getattr(spec, key) >= 0:
            raise ScenarioError(f"{name}.{key}: must not be negative, got {getattr(spec, key)!r}")
    if spec.desired_tip_mass_kg is not None:
        if spec.controller != "general":
            raise ScenarioError(f"{name}.desired_tip_mass_kg: a chosen tip inertia is eq. 22, the general law's; set controller: general")
        if not spec.desired_tip_mass_kg > 0:
            raise ScenarioError(f"{name}.desired_tip_mass_kg: must be positive, got {spec.desired_tip_mass_kg!r}")
    if not spec.alpha <= 1.0:
        raise ScenarioError(f"{name}.alpha: the seed's stable contact needs alpha <= 1, got {spec.alpha!r}")
    if scenario.objects:
        raise ScenarioError("objects: the extended_impedance task's one object is its wall (extended_impedance.wall_x_m)")
    if scenario.plant_config.contact_model not in WALL_CONTACT_MODELS:
        raise ScenarioError(f"plant_config.contact_model: the wall's contact is {' | '.join(WALL_CONTACT_MODELS)}, got {scenario.plant_config.contact_model!r}")
    if not scenario.plant_config.time_step <= spec.control_period_s / 10:
        raise ScenarioError(f"plant_config.time_step: the plant must step at least 10 times per control period ({spec.control_period_s} s)")
    if not spec.turn_duration_s + spec.move_duration_s + spec.dwell_average_s <= scenario.duration_s:
        raise ScenarioError("duration_s: shorter than the turn, the move and the dwell's average")
