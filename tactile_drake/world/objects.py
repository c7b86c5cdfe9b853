"""The world's objects: boxes, cylinders, spheres and tables of a material, welded in place."""

import dataclasses
import math

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    ProximityProperties,
)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant

from tactile_drake.world.contact_probe import STIFFNESS_WINDOW_N, make_shape, shape_depth_m
from tactile_drake.world.materials import Material, calibrated_pressure_gradient
from tactile_drake.world.object_spec import ObjectSpec, resolve_material

# The mesh resolution of compliant objects. A box's pressure field is exact at any hint; a
# cylinder's or a sphere's round surface (radius r) is faceted, each facet of width h turning the
# surface by h / r. A facet is harmless if either
#   - it turns the surface little, h <= r / 8 (7 degrees): the contact force, whose direction
#     locates the contact, then swings little as the contact crosses from facet to facet; or
#   - the contact patch spans it: pressed in by delta, a round surface meets the forearm over a
#     half-width sqrt(2 r delta), so the force law is the round surface's where h is no wider
#     (its facets then sag h^2 / (8 r), at most a quarter of delta).
# The hint is the coarser of the two, with delta = F / k at the stiffness window's upper force
# (k the material's flat-face stiffness), kept within 5-10 mm. Measured on the stiffness probe's
# wooden post (r = 0.04 m, delta = 0.35 mm, hint 5.3 mm): at 10 mm the contact point came 5.04 mm
# off at 0.18 m from the elbow (5 mm allowed), at 6.7 mm 6.3 mm, at 5.3 mm 2.4 mm. The wooden log
# (r = 0.09 m) keeps 10 mm, at which its contour and force match 5 mm's to 0.1 mm and 0.3 %; soft
# objects, whose patch is centimetres wide, 10 mm.
OBJECT_MESH_RESOLUTION_M = 0.010  # the coarsest hint, and every box's
FINEST_OBJECT_MESH_RESOLUTION_M = 0.005
FACET_TURN_RAD = 1.0 / 8.0


def mesh_resolution_m(shape: str, size_m, stiffness_n_per_m: float) -> float:
    """The hydroelastic resolution hint of a compliant `shape` of `size_m` and flat-face
    stiffness `stiffness_n_per_m` (see above): h = max(r FACET_TURN_RAD, sqrt(2 r F / k)), F the
    stiffness window's upper force, within FINEST_OBJECT_MESH_RESOLUTION_M and
    OBJECT_MESH_RESOLUTION_M."""
    if shape not in ("cylinder", "sphere"):
        return OBJECT_MESH_RESOLUTION_M
    radius_m = size_m[0]
    patch_half_width_m = math.sqrt(2.0 * radius_m * STIFFNESS_WINDOW_N[1] / stiffness_n_per_m)
    hint_m = max(radius_m * FACET_TURN_RAD, patch_half_width_m)
    return min(max(hint_m, FINEST_OBJECT_MESH_RESOLUTION_M), OBJECT_MESH_RESOLUTION_M)


@dataclasses.dataclass(frozen=True)
class PlacedObject:
    spec: ObjectSpec
    material: Material
    shape: str  # the Drake shape kind: a table is a box
    X_WO: RigidTransform  # the object's pose in the world
    hydroelastic_modulus_pa: float
    geometry_id: object  # pydrake GeometryId of the collision geometry
    resolution_hint_m: float = OBJECT_MESH_RESOLUTION_M  # its mesh's (the truth probe meets the same)


def object_pose(spec: ObjectSpec) -> RigidTransform:
    return RigidTransform(RollPitchYaw(np.radians(spec.rpy_deg)), np.asarray(spec.position_m))


def compliant_properties(material: Material, shape: str, size_m, resolution_m: float):
    """The proximity properties of a compliant-hydroelastic `shape` of `material`: its modulus
    (the material's, or its calibrated pressure gradient over the shape's depth, so that its
    stiffness is the material's whatever the size), its mesh's resolution hint, its dissipation
    and friction. Returns (ProximityProperties, the modulus in Pa)."""
    modulus = material.hydroelastic_modulus_pa or calibrated_pressure_gradient(material.stiffness_n_per_m) * shape_depth_m(shape, size_m)
    props = ProximityProperties()
    AddCompliantHydroelasticProperties(resolution_m, modulus, props)
    mu = material.friction_coefficient
    AddContactMaterial(material.hunt_crossley_dissipation_s_per_m, None, CoulombFriction(mu, mu), props)
    props.AddProperty("material", "relaxation_time", material.relaxation_time_s)
    return props, modulus


def add_object(plant: MultibodyPlant, spec: ObjectSpec, resolution_scale: float = 1.0) -> PlacedObject:
    """Registers `spec` as compliant-hydroelastic collision and visual geometry on the world, its
    mesh resolution hint `mesh_resolution_m` times `resolution_scale`."""
    material = resolve_material(spec.material)
    shape = "box" if spec.shape == "table" else spec.shape
    resolution_m = mesh_resolution_m(shape, spec.size_m, material.stiffness_n_per_m) * resolution_scale
    props, modulus = compliant_properties(material, shape, spec.size_m, resolution_m)
    X_WO = object_pose(spec)
    geometry = make_shape(shape, spec.size_m)
    geometry_id = plant.RegisterCollisionGeometry(
        plant.world_body(), X_WO, geometry, spec.name, props
    )
    plant.RegisterVisualGeometry(
        plant.world_body(), X_WO, geometry, spec.name + "_visual", np.asarray(material.rgba)
    )
    return PlacedObject(spec, material, shape, X_WO, modulus, geometry_id, resolution_m)


def outward_normal_O(shape: str, size_m, point_O) -> np.ndarray:
    """The outward unit normal of the undeformed surface nearest `point_O` (object frame)."""
    p = np.asarray(point_O, dtype=float)
    if shape in ("box", "table"):
        half = np.asarray(size_m) / 2.0
        axis = int(np.argmax(np.abs(p) - half))  # the face whose plane is nearest (or crossed)
        normal = np.zeros(3)
        normal[axis] = 1.0 if p[axis] >= 0 else -1.0
        return normal
    if shape == "cylinder":
        radius, half_length = size_m[0], size_m[1] / 2.0
        radial = np.array([p[0], p[1], 0.0])
        if abs(p[2]) - half_length > np.linalg.norm(radial) - radius:
            return np.array([0.0, 0.0, 1.0 if p[2] >= 0 else -1.0])
        return radial / np.linalg.norm(radial)
    if shape == "sphere":
        return p / np.linalg.norm(p)
    raise ValueError(f"unknown shape {shape!r}")
