"""What a scenario says of an object (its `objects:` entries): its shape, size, pose and material,
a library name or a custom stiffness, and that material resolved. `core/scenario.py` reads and
validates them; `objects.py` places them in the plant."""

import dataclasses
import math
import typing

from tactile_drake.world.materials import custom_material, material_by_name, modulus_material


@dataclasses.dataclass
class CustomMaterial:
    # Nominal secant stiffness on the reference block (see tactile_drake.world.materials), N/m.
    stiffness_n_per_m: float = math.nan
    # Or the material's Young's modulus, Pa, for a hard material (hard wood, acrylic): Drake's
    # hydroelastic modulus is set to it (`materials.modulus_material`).
    youngs_modulus_pa: float = math.nan


@dataclasses.dataclass
class ObjectSpec:
    # Name of the object in the plant and in Meshcat.
    name: str = "object"
    # box | cylinder | sphere | table (a table is a large box).
    shape: str = "box"
    # box and table [x, y, z]; cylinder [radius, length]; sphere [radius]; metres.
    size_m: typing.List[float] = dataclasses.field(default_factory=lambda: [0.1, 0.1, 0.1])
    # Position of the object's centre in the world (the shoulder is the origin), metres.
    position_m: typing.List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    # Orientation as roll, pitch, yaw, degrees (a cylinder's axis is its z).
    rpy_deg: typing.List[float] = dataclasses.field(default_factory=lambda: [0.0, 0.0, 0.0])
    # A library name (sponge, rubber_sponge, rubber, wood, aluminium), {stiffness_n_per_m: k} or
    # {youngs_modulus_pa: E}.
    material: typing.Union[str, CustomMaterial] = "wood"


def resolve_material(material):
    """The library Material of a scenario's `material` value."""
    if isinstance(material, CustomMaterial):
        if not math.isnan(material.youngs_modulus_pa):
            return modulus_material(material.youngs_modulus_pa)
        return custom_material(material.stiffness_n_per_m)
    return material_by_name(material)
