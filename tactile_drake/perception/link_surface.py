"""The collision surface of each link of an arm, from its model file: points spread over it with
their outward normals, in the link's frame, for the contact point's isolation
(`perception.contact_point_isolation`). This is the arm's own model of its shape, as a real arm's
controller has its CAD; nothing of the world.

A link is the joint's child body with every body welded to it (a hand on the last link). Its
surface is the union of its collision primitives' (spheres and cylinders, as the Panda's
collision model has them): each primitive's surface is sampled at about `spacing_m`, and the
points inside another primitive of the same link dropped.
"""

import numpy as np
from pydrake.geometry import Cylinder, Sphere
from pydrake.multibody.plant import AddMultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from tactile_drake.arms import arm_description
from tactile_drake.arms.parse import add_arm


def sphere_points(radius_m: float, spacing_m: float):
    """A Fibonacci lattice on a sphere about the origin: (points (N, 3), outward normals)."""
    count = max(12, int(np.ceil(4.0 * np.pi * radius_m**2 / spacing_m**2)))
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    phi = np.pi * (1.0 + 5.0**0.5) * k
    normals = np.stack([np.sqrt(1.0 - z**2) * np.cos(phi), np.sqrt(1.0 - z**2) * np.sin(phi), z], axis=1)
    return radius_m * normals, normals


def cylinder_points(radius_m: float, length_m: float, spacing_m: float):
    """A cylinder about the origin along z: its side on a grid and its two caps on rings."""
    around = max(8, int(np.ceil(2.0 * np.pi * radius_m / spacing_m)))
    along = max(2, int(np.ceil(length_m / spacing_m)) + 1)
    angle = 2.0 * np.pi * np.arange(around) / around
    z = np.linspace(-length_m / 2, length_m / 2, along)
    A, Z = np.meshgrid(angle, z)
    side_n = np.stack([np.cos(A).ravel(), np.sin(A).ravel(), np.zeros(A.size)], axis=1)
    side = side_n * radius_m + np.stack([np.zeros(Z.size), np.zeros(Z.size), Z.ravel()], axis=1)
    caps, caps_n = [], []
    for sign in (-1.0, 1.0):
        for rho in np.arange(0.0, radius_m, spacing_m):
            m = max(1, int(np.ceil(2.0 * np.pi * rho / spacing_m)))
            a = 2.0 * np.pi * np.arange(m) / m
            caps.append(np.stack([rho * np.cos(a), rho * np.sin(a), np.full(m, sign * length_m / 2)], axis=1))
            caps_n.append(np.tile([0.0, 0.0, sign], (m, 1)))
    return np.vstack([side, *caps]), np.vstack([side_n, *caps_n])


def primitive_signed_distance(shape, X_LG, points_L) -> np.ndarray:
    """Signed distance (m, negative inside) of points (link frame) to a sphere or a z-cylinder
    at pose X_LG."""
    p = X_LG.inverse().multiply(np.asarray(points_L).T).T
    if isinstance(shape, Sphere):
        return np.linalg.norm(p, axis=1) - shape.radius()
    radial = np.linalg.norm(p[:, :2], axis=1) - shape.radius()
    axial = np.abs(p[:, 2]) - shape.length() / 2
    outside = np.linalg.norm(np.stack([np.maximum(radial, 0.0), np.maximum(axial, 0.0)], axis=1), axis=1)
    return outside + np.minimum(np.maximum(radial, axial), 0.0)


def link_surfaces(arm_name: str, spacing_m: float = 0.01) -> dict:
    """link index (0-based, base to tip) -> (points (N, 3), outward normals (N, 3)) in the frame of
    the body that joint moves, over the link and the bodies welded to it."""
    description = arm_description(arm_name)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(description.default_plant_config(), builder)
    instance = add_arm(plant, arm_name)
    plant.Finalize()
    context = plant.CreateDefaultContext()
    inspector = scene_graph.model_inspector()
    surfaces = {}
    for k, name in enumerate(description.joint_names):
        link = plant.GetJointByName(name, instance).child_body()
        X_WL = link.EvalPoseInWorld(context)
        primitives = []
        for body in plant.GetBodiesWeldedTo(link):
            X_LB = X_WL.inverse() @ body.EvalPoseInWorld(context)
            for geometry in plant.GetCollisionGeometriesForBody(body):
                shape = inspector.GetShape(geometry)
                if isinstance(shape, (Sphere, Cylinder)):
                    primitives.append((shape, X_LB @ inspector.GetPoseInFrame(geometry)))
        points, normals = [], []
        for i, (shape, X_LG) in enumerate(primitives):
            p_G, n_G = sphere_points(shape.radius(), spacing_m) if isinstance(shape, Sphere) else cylinder_points(shape.radius(), shape.length(), spacing_m)
            p_L = X_LG.multiply(p_G.T).T
            n_L = (X_LG.rotation().matrix() @ n_G.T).T
            keep = np.ones(len(p_L), bool)
            for j, (other, X_LO) in enumerate(primitives):
                if j != i:
                    keep &= primitive_signed_distance(other, X_LO, p_L) > -1e-6
            points.append(p_L[keep])
            normals.append(n_L[keep])
        if points:
            surfaces[k] = (np.vstack(points), np.vstack(normals))
    return surfaces
