"""The material library: name -> hydroelastic properties and nominal stiffness.

A material is defined by its *stiffness* in the sense of `contact_probe`: the secant stiffness,
normal force over the object's own deformation between the forces of `STIFFNESS_WINDOW_N`, when the
forearm presses the flat face of the reference block. The four compliant materials take the
object stiffnesses k_o of seed 000, Table II; aluminium, which the seed treats as rigid
(k_o ~ infinity) to calibrate the arm's own stiffness k_r, is given a stiffness far above the rest.

The hydroelastic model is parametrised by a pressure gradient G (Pa/m): an object of depth h (see
`shape_depth_m`) gets Drake's hydroelastic modulus E = G h. `calibrated_pressure_gradient` finds the
G whose reference-block probe measures the wanted stiffness; custom stiffnesses map through the
same calibration.
"""

import dataclasses
import functools
import math

from scipy.optimize import brentq

from tactile_drake.world.contact_probe import reference_block_stiffness_n_per_m

# Seed 000, Table II: object stiffness k_o in N/m.
TABLE_II_STIFFNESS_N_PER_M = {
    "sponge": 282.04,
    "rubber_sponge": 1325.92,
    "rubber": 7223.94,
    "wood": 8562.90,
}


@dataclasses.dataclass(frozen=True)
class Material:
    name: str
    stiffness_n_per_m: float  # nominal secant stiffness on the reference block
    hunt_crossley_dissipation_s_per_m: float  # Drake's hydroelastic dissipation (TAMSI, lagged)
    relaxation_time_s: float  # SAP's Kelvin-Voigt dissipation (SAP ignores Hunt-Crossley)
    friction_coefficient: float  # Coulomb friction against the arm (static = dynamic)
    rgba: tuple  # colour in Meshcat
    # Drake's hydroelastic modulus, Pa, where the material gives it (`modulus_material`); None:
    # from the stiffness's calibrated pressure gradient times the object's depth.
    hydroelastic_modulus_pa: float | None = None


# Dissipation and friction are typical values (foams are lossy and grippy, metal is neither).
# Dissipation is kept low enough that stiffness measured in motion is the elastic stiffness: the
# viscous share of the force is tau_r * (d delta/dt) / delta, under 3 % at the stiffness probe's
# rates (SAP's default relaxation time, 0.1 s a geometry, would make it several times the
# elastic force on wood). Hunt-Crossley: F = F_elastic (1 + d v), under 4 % at 17 mm/s.
LIBRARY = {
    "sponge": Material("sponge", TABLE_II_STIFFNESS_N_PER_M["sponge"], 2.0, 0.01, 0.8, (0.95, 0.85, 0.25, 1.0)),
    "rubber_sponge": Material(
        "rubber_sponge", TABLE_II_STIFFNESS_N_PER_M["rubber_sponge"], 1.5, 0.005, 0.9, (0.35, 0.55, 0.85, 1.0)
    ),
    "rubber": Material("rubber", TABLE_II_STIFFNESS_N_PER_M["rubber"], 1.0, 0.002, 1.0, (0.15, 0.15, 0.15, 1.0)),
    "wood": Material("wood", TABLE_II_STIFFNESS_N_PER_M["wood"], 0.5, 0.002, 0.5, (0.6, 0.4, 0.2, 1.0)),
    "aluminium": Material("aluminium", 2.0e6, 0.2, 0.001, 0.3, (0.75, 0.78, 0.82, 1.0)),
}

# Objects at least this stiff are dangerous to strike (seed 000: rubber, wood and metal are;
# sponge and rubber sponge are not). The class is decided on the stiffness the forearm feels,
# which is what sets the force of an impact (F = v sqrt(k m) for a mass m striking at speed v),
# and that depends on the contact's shape as well as the material: across a flat face the
# library's materials measure 282, 1326, 7224, 8563 N/m (Table II); across a post of 0.04 m
# radius 192, 663, 2379, 2699 N/m. The threshold is the geometric mean of the two nearest values
# on either side over both shapes (1326 N/m: rubber sponge, flat; 2379 N/m: rubber, post), so
# an estimate may be 33 % off before a class changes.
DANGER_THRESHOLD_N_PER_M = 1776.0


def danger_class(stiffness_n_per_m: float) -> str:
    """'safe' or 'dangerous' by stiffness."""
    return "dangerous" if stiffness_n_per_m >= DANGER_THRESHOLD_N_PER_M else "safe"


_CUSTOM_RGBA = (0.55, 0.75, 0.45, 1.0)
# Stiffnesses the calibration can reach: below, 3 N needs more than the probe's depth.
MIN_STIFFNESS_N_PER_M = 200.0
MAX_STIFFNESS_N_PER_M = 1.0e8
# The bracket of the calibration's search; its ends measure about 180 N/m and 4e9 N/m.
_MIN_GRADIENT_PA_PER_M = 3.0e4
_MAX_GRADIENT_PA_PER_M = 1.0e14


def custom_material(stiffness_n_per_m: float) -> Material:
    """A material of the given nominal stiffness, with dissipation interpolated on the library's."""
    k = float(stiffness_n_per_m)
    if not math.isfinite(k) or not MIN_STIFFNESS_N_PER_M <= k <= MAX_STIFFNESS_N_PER_M:
        raise ValueError(
            f"stiffness_n_per_m must be a number in [{MIN_STIFFNESS_N_PER_M:g}, "
            f"{MAX_STIFFNESS_N_PER_M:g}] N/m, got {stiffness_n_per_m!r}"
        )
    # Softer materials are lossier: log-linear between sponge (282 N/m, 2 s/m) and aluminium.
    soft, hard = LIBRARY["sponge"], LIBRARY["aluminium"]
    s = (math.log(k) - math.log(soft.stiffness_n_per_m)) / (
        math.log(hard.stiffness_n_per_m) - math.log(soft.stiffness_n_per_m)
    )
    s = min(max(s, 0.0), 1.0)
    dissipation = math.exp(
        (1 - s) * math.log(soft.hunt_crossley_dissipation_s_per_m)
        + s * math.log(hard.hunt_crossley_dissipation_s_per_m)
    )
    relaxation = math.exp((1 - s) * math.log(soft.relaxation_time_s) + s * math.log(hard.relaxation_time_s))
    return Material(f"custom_{k:g}", k, dissipation, relaxation, 0.6, _CUSTOM_RGBA)


def modulus_material(youngs_modulus_pa: float) -> Material:
    """A hard material given by its Young's modulus E (Pa): Drake's hydroelastic modulus is E
    itself, so that the object's pressure rises as E d / depth (`contact_probe.shape_depth_m`):
    an elastic foundation as deep as the object, whatever its size (`world.impact` holds its
    strike against Hertz's and against the simulated one). Its nominal stiffness is the
    calibration's ceiling (MAX_STIFFNESS_N_PER_M: far stiffer than the forearm's probe resolves),
    its dissipation and friction as a custom material of that stiffness (aluminium's)."""
    E = float(youngs_modulus_pa)
    if not math.isfinite(E) or not 1.0e6 <= E <= 1.0e12:
        raise ValueError(f"youngs_modulus_pa must be a number in [1e6, 1e12] Pa, got {youngs_modulus_pa!r}")
    hard = custom_material(MAX_STIFFNESS_N_PER_M)
    return dataclasses.replace(hard, name=f"modulus_{E:g}", hydroelastic_modulus_pa=E)


def material_by_name(name: str) -> Material:
    """A library material; raises ValueError naming the choices for an unknown name."""
    try:
        return LIBRARY[name]
    except KeyError:
        raise ValueError(
            f"unknown material {name!r}; choose one of {', '.join(LIBRARY)} "
            "or give {stiffness_n_per_m: k}"
        ) from None


@functools.lru_cache(maxsize=None)
def calibrated_pressure_gradient(stiffness_n_per_m: float) -> float:
    """The pressure gradient G (Pa/m) whose reference-block probe measures `stiffness_n_per_m`.

    The probe's stiffness rises monotonically with G (about as G^(2/3) where the contact is a
    cylinder on a face, linearly where the penetration is below the forearm's facet height), so a
    bracketed root search in log G finds it to 1e-6 relative.
    """
    target = math.log(stiffness_n_per_m)

    def residual(log_gradient):
        return math.log(reference_block_stiffness_n_per_m(math.exp(log_gradient))) - target

    return math.exp(brentq(residual, math.log(_MIN_GRADIENT_PA_PER_M), math.log(_MAX_GRADIENT_PA_PER_M), xtol=1e-7))
