"""The world's objects: boxes, cylinders, spheres and tables of a material, welded in place."""

import dataclasses

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    ProximityProperties,
)
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import CoulombFriction, MultibodyPlant

from tactile_drake.contact_probe import make_shape, shape_depth_m
from tactile_drake.materials import Material, calibrated_pressure_gradient
from tactile_drake.scenario import ObjectSpec, resolve_material

# The mesh resolution of compliant objects (their pressure fields are exact for these shapes;
# the hint only matters for cylinders and spheres): 10 mm, the truth probe's own
# (contact_probe.py), so that the simulated arm and the probe that scores it meet the same mesh.
# It was 5 mm: 10 mm takes 37 % off the plant's cost on the wooden log (measured side by side on
# the stock stand-in) and more on sponge, and a log's 90 mm radius faceted at 10 mm is within
# 0.14 mm of round.
OBJECT_MESH_RESOLUTION_M = 0.010


@dataclasses.dataclass(frozen=True)
class PlacedObject:
    spec: ObjectSpec
    material: Material
    shape: str  # the Drake shape kind: a table is a box
    X_WO: RigidTransform  # the object's pose in the world
    hydroelastic_modulus_pa: float
    geometry_id: object  # pydrake GeometryId of the collision geometry


def object_pose(spec: ObjectSpec) -> RigidTransform:
    return RigidTransform(RollPitchYaw(np.radians(spec.rpy_deg)), np.asarray(spec.position_m))


def add_object(plant: MultibodyPlant, spec: ObjectSpec, resolution_scale: float = 1.0) -> PlacedObject:
    """Registers `spec` as compliant-hydroelastic collision and visual geometry on the world, its
    mesh resolution hint OBJECT_MESH_RESOLUTION_M times `resolution_scale`."""
    material = resolve_material(spec.material)
    shape = "box" if spec.shape == "table" else spec.shape
    modulus = calibrated_pressure_gradient(material.stiffness_n_per_m) * shape_depth_m(
        shape, spec.size_m
    )
    props = ProximityProperties()
    AddCompliantHydroelasticProperties(OBJECT_MESH_RESOLUTION_M * resolution_scale, modulus, props)
    mu = material.friction_coefficient
    AddContactMaterial(
        material.hunt_crossley_dissipation_s_per_m, None, CoulombFriction(mu, mu), props
    )
    props.AddProperty("material", "relaxation_time", material.relaxation_time_s)
    X_WO = object_pose(spec)
    geometry = make_shape(shape, spec.size_m)
    geometry_id = plant.RegisterCollisionGeometry(
        plant.world_body(), X_WO, geometry, spec.name, props
    )
    plant.RegisterVisualGeometry(
        plant.world_body(), X_WO, geometry, spec.name + "_visual", np.asarray(material.rgba)
    )
    return PlacedObject(spec, material, shape, X_WO, modulus, geometry_id)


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
