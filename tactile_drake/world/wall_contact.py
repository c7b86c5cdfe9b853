"""Seed 002's environment: a rigid vertical wall and the contact between it and the arm's tip
sphere, as the seed's linear spring (point contact, the default) or hydroelastic.

Point contact. Drake combines the two geometries' point stiffnesses in series,
k = k_1 k_2 / (k_1 + k_2): both get 2 K_e, so k = K_e exactly. Hunt-Crossley dissipation is 0
on both and friction is 0, so the normal force is f = K_e delta at every speed: the seed's
f_x = K_e delta x with no damping or friction. The plant's discrete approximation (the planar
arm's default plant, `arms/planar3.py`) is "lagged" (Castro et al.'s convex approximation of
the Hunt-Crossley model, solved by SAP): with zero
dissipation it is an exact linear spring at rest. SAP's own linear model ("sap") regularises a
stiff contact (its near-rigid threshold) and measured 0.7 % stiffer in the static test of
tests/test_extended_impedance.py, so it is not used.

Hydroelastic. The wall is a compliant-hydroelastic box (its pressure field rises linearly with
depth, E over the box's half-thickness per metre) and the tip a rigid-hydroelastic sphere. A
sphere of radius R pressed delta into such a field carries F = (E / h) V(delta) with V the
volume of the cap inside, pi delta^2 (R - delta / 3): F grows as delta^2, so its stiffness
dF/d delta is no constant. `calibrated_wall_modulus_pa` chooses E so that the stiffness at the
seed's steady force (56 N) is K_e; F(delta) is measured on Drake's own meshes, not the formula.
"""

import functools

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddContactMaterial,
    AddRigidHydroelasticProperties,
    Box,
    FramePoseVector,
    GeometryFrame,
    GeometryInstance,
    HydroelasticContactRepresentation,
    ProximityProperties,
    RoleAssign,
    SceneGraph,
    Sphere,
)
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction
from scipy.optimize import brentq

# The wall: a box behind its surface, thick along x, tall across the arm's plane, m.
WALL_SIZE_M = np.array([0.10, 0.60, 0.20])
# The rigid tip sphere's surface mesh resolution for hydroelastic contact, m: 1 mm keeps a contact
# query near 2 ms (0.5 mm: 7 ms; a run makes some 65 000 in contact); the calibration measures F on
# this same mesh.
TIP_RESOLUTION_HINT_M = 0.001
# The force at which the hydroelastic wall's stiffness is calibrated to K_e (the seed's steady
# force, eq. of `redundancy.static_contact_force_n`), N.
CALIBRATION_FORCE_N = 56.0

POINT = "point"
HYDROELASTIC = "hydroelastic"


def _frictionless(props: ProximityProperties, point_stiffness_n_per_m) -> ProximityProperties:
    AddContactMaterial(0.0, point_stiffness_n_per_m, CoulombFriction(0.0, 0.0), props)
    return props


def set_tip_contact(plant, scene_graph, tip_body, contact_model: str, stiffness_n_per_m: float) -> None:
    """Gives the tip body's collision geometry its contact properties (before Finalize)."""
    (geometry,) = plant.GetCollisionGeometriesForBody(tip_body)
    props = _frictionless(ProximityProperties(), 2.0 * stiffness_n_per_m)
    if contact_model == HYDROELASTIC:
        AddRigidHydroelasticProperties(TIP_RESOLUTION_HINT_M, props)
    scene_graph.AssignRole(plant.get_source_id(), geometry, props, RoleAssign.kReplace)


def wall_pose(surface_x_m: float) -> RigidTransform:
    """The wall box's pose: its face towards the arm at x = `surface_x_m`."""
    return RigidTransform([surface_x_m + WALL_SIZE_M[0] / 2, 0.0, 0.0])


def add_wall(plant, surface_x_m: float, contact_model: str, stiffness_n_per_m: float, modulus_pa: float | None = None):
    """Registers the wall on the world: its surface at x = `surface_x_m` (m). Returns its
    collision geometry's id."""
    props = _frictionless(ProximityProperties(), 2.0 * stiffness_n_per_m)
    if contact_model == HYDROELASTIC:
        AddCompliantHydroelasticProperties(WALL_SIZE_M[0] / 4, modulus_pa, props)
    X = wall_pose(surface_x_m)
    shape = Box(*WALL_SIZE_M)
    geometry = plant.RegisterCollisionGeometry(plant.world_body(), X, shape, "wall", props)
    plant.RegisterVisualGeometry(plant.world_body(), X, shape, "wall_visual", np.array([0.7, 0.6, 0.5, 0.6]))
    return geometry


def hydroelastic_force_n(modulus_pa: float, penetration_m: float, radius_m: float) -> float:
    """The normal force of Drake's hydroelastic contact when the rigid tip sphere (radius
    `radius_m`, mesh `TIP_RESOLUTION_HINT_M`) is pressed `penetration_m` into the wall of
    hydroelastic modulus `modulus_pa`: the pressure integrated over SceneGraph's contact surface
    (what the plant applies without dissipation), each triangle's area times the mean of its
    vertices' pressures times its normal's x."""
    scene_graph, context, source, frame = _hydroelastic_probe(radius_m)
    poses = FramePoseVector()
    poses.set_value(frame, RigidTransform([-radius_m + penetration_m, 0.0, 0.0]))
    scene_graph.get_source_pose_port(source).FixValue(context, poses)
    query = scene_graph.get_query_output_port().Eval(context)
    force = 0.0
    for surface in query.ComputeContactSurfaces(HydroelasticContactRepresentation.kTriangle):
        mesh, field = surface.tri_mesh_W(), surface.tri_e_MN()
        for f in range(mesh.num_elements()):
            face = mesh.element(f)
            pressure = np.mean([field.EvaluateAtVertex(face.vertex(i)) for i in range(3)])
            force += mesh.area(f) * pressure * abs(mesh.face_normal(f)[0])
    return float(modulus_pa * force)


@functools.lru_cache(maxsize=4)
def _hydroelastic_probe(radius_m: float):
    """A SceneGraph with the wall (modulus 1 Pa: the force scales with it) and a movable sphere."""
    scene_graph = SceneGraph()
    source = scene_graph.RegisterSource("probe")
    frame = scene_graph.RegisterFrame(source, GeometryFrame("sphere"))
    sphere = scene_graph.RegisterGeometry(source, frame, GeometryInstance(RigidTransform(), Sphere(radius_m), "sphere"))
    props = ProximityProperties()
    AddRigidHydroelasticProperties(TIP_RESOLUTION_HINT_M, props)
    scene_graph.AssignRole(source, sphere, props)
    wall = scene_graph.RegisterAnchoredGeometry(source, GeometryInstance(wall_pose(0.0), Box(*WALL_SIZE_M), "wall"))
    props = ProximityProperties()
    AddCompliantHydroelasticProperties(WALL_SIZE_M[0] / 4, 1.0, props)
    scene_graph.AssignRole(source, wall, props)
    return scene_graph, scene_graph.CreateDefaultContext(), source, frame


def hydroelastic_stiffness_n_per_m(modulus_pa: float, penetration_m: float, radius_m: float, relative_step: float = 0.05) -> float:
    """dF/d delta of `hydroelastic_force_n`, by a central difference over +/- 5 % of delta (the
    meshes make F piecewise smooth)."""
    d = relative_step * penetration_m
    return (hydroelastic_force_n(modulus_pa, penetration_m + d, radius_m) - hydroelastic_force_n(modulus_pa, penetration_m - d, radius_m)) / (2 * d)


@functools.lru_cache(maxsize=8)
def calibrated_wall_modulus_pa(stiffness_n_per_m: float, radius_m: float, force_n: float = CALIBRATION_FORCE_N):
    """(E, delta): the hydroelastic modulus (Pa) at which the wall's stiffness dF/d delta equals
    `stiffness_n_per_m` where the force is `force_n`, and the penetration there (m).

    F is proportional to E at a given penetration, so the penetration delta* is where
    F / (dF/d delta) = force_n / stiffness (for F ~ delta^2 that is delta* = 2 force_n / K_e),
    and E = force_n / F(delta*) at E = 1.
    """
    target = force_n / stiffness_n_per_m

    def residual(log_delta):
        delta = float(np.exp(log_delta))
        return hydroelastic_force_n(1.0, delta, radius_m) / hydroelastic_stiffness_n_per_m(1.0, delta, radius_m) - target

    delta = float(np.exp(brentq(residual, np.log(0.5 * target), np.log(8.0 * target), xtol=1e-6)))
    return force_n / hydroelastic_force_n(1.0, delta, radius_m), delta

