"""The contact point's isolation (perception/contact_point_isolation.py, link_surface.py,
contact_point_isolator.py) against numbers and synthetic contacts on the Panda's own model:
a contact on the last link is found exactly; on link 4 (four joints before it, five unknowns)
the answer is ambiguous and its candidate set holds the true point."""

import numpy as np
import pytest
from pydrake.geometry import Cylinder, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.tree import JacobianWrtVariable

from tactile_drake.arms.parse import arm_model_plant
from tactile_drake.perception.contact_point_isolation import cone_edges, fit_force_in_cone, isolate, unconstrained_residuals
from tactile_drake.perception.contact_point_isolator import point_jacobians_T, refine_point
from tactile_drake.perception.link_surface import cylinder_points, link_surfaces, primitive_signed_distance, sphere_points
from tactile_drake.perception.rigid_arm_dynamics import RigidArmDynamics

POSE_RAD = np.radians([0.0, -23.0, 0.0, -115.0, 0.0, 97.0, 46.0])


@pytest.fixture(scope="module")
def panda():
    return RigidArmDynamics("panda"), link_surfaces("panda", 0.01)


def test_cone_edges_lie_at_the_friction_angle_about_the_inward_normal():
    n = np.array([0.0, 0.0, 1.0])
    edges = cone_edges(n, 0.5)
    np.testing.assert_allclose(np.linalg.norm(edges, axis=1), 1.0)
    np.testing.assert_allclose(edges @ -n, np.cos(np.arctan(0.5)), atol=1e-12)


def test_a_force_in_the_cone_is_fitted_and_a_pull_is_not():
    J_T = np.array([[0.0, -0.3, 0.1], [0.2, 0.0, -0.4], [-0.1, 0.5, 0.0], [0.3, 0.1, 0.2]])
    edges = cone_edges([0.0, 0.0, 1.0], 0.5)
    push = np.array([2.0, -1.0, -10.0])  # into the surface, 0.22 of tan: inside the 0.5 cone
    force, residual = fit_force_in_cone(J_T, J_T @ push, edges, np.full(4, 0.01))
    np.testing.assert_allclose(force, push, atol=0.02)
    assert residual < 1.0
    _, pulled = fit_force_in_cone(J_T, J_T @ -push, edges, np.full(4, 0.01))
    assert pulled > 1e4


def test_surface_samples_lie_on_their_primitives():
    p, n = sphere_points(0.05, 0.01)
    np.testing.assert_allclose(np.linalg.norm(p, axis=1), 0.05)
    np.testing.assert_allclose(np.einsum("ij,ij->i", p, n), 0.05)
    p, n = cylinder_points(0.03, 0.1, 0.01)
    d = primitive_signed_distance(Cylinder(0.03, 0.1), RigidTransform(), p)
    np.testing.assert_allclose(d, 0.0, atol=1e-12)
    # A point 1 cm inside a sphere of 5 cm, and one 1 cm out beside a cylinder's side.
    assert primitive_signed_distance(Sphere(0.05), RigidTransform(), [[0.04, 0.0, 0.0]])[0] == pytest.approx(-0.01)
    assert primitive_signed_distance(Cylinder(0.03, 0.1), RigidTransform(), [[0.04, 0.0, 0.0]])[0] == pytest.approx(0.01)


def test_a_links_surface_is_its_primitives_union(panda):
    """Link 4's two spheres and cylinder: no sample lies inside another of them, and every sample
    lies on one (within 1e-9 m)."""
    _, surfaces = panda
    points, normals = surfaces[3]
    primitives = [(Cylinder(0.09, 0.12), RigidTransform()), (Sphere(0.09), RigidTransform([0, 0, 0.06])), (Sphere(0.09), RigidTransform([0, 0, -0.06]))]
    distances = np.array([primitive_signed_distance(shape, X, points) for shape, X in primitives])
    assert distances.min() > -1e-6
    assert np.all(np.abs(distances).min(axis=0) < 1e-9)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0)


def _synthetic(panda, link, index, force_scale=15.0):
    dynamics, surfaces = panda
    points, normals, jacobians_T = point_jacobians_T(dynamics, POSE_RAD, link, *surfaces[link])
    force = -force_scale * normals[index] + 2.0 * np.cross(normals[index], [0.0, 0.0, 1.0])
    noise = np.random.default_rng(link).normal(0.0, 0.01, link + 1)
    return points, normals, jacobians_T, force, jacobians_T[index] @ force + noise


def test_the_point_jacobians_are_drakes(panda):
    dynamics, surfaces = panda
    plant, instance = arm_model_plant("panda")
    context = plant.CreateDefaultContext()
    plant.SetPositions(context, POSE_RAD)
    for link in (2, 6):
        points, _, jacobians_T = point_jacobians_T(dynamics, POSE_RAD, link, *surfaces[link])
        body = plant.GetBodyByName(dynamics.link_bodies[link], instance)
        for i in (0, len(points) // 2):
            p_B = body.EvalPoseInWorld(context).inverse().multiply(points[i])
            J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, body.body_frame(), p_B, plant.world_frame(), plant.world_frame())
            np.testing.assert_allclose(jacobians_T[i], J[:, : link + 1].T, atol=1e-12)


def test_a_contact_on_the_last_link_is_found(panda):
    points, normals, jacobians_T, force, torque = _synthetic(panda, 6, 700)
    found = isolate(points, normals, jacobians_T, torque, np.full(7, 0.01))
    assert not found.ambiguous and np.linalg.norm(found.point_W - points[700]) < 1e-9
    np.testing.assert_allclose(found.force_W, force, atol=0.1)


def test_a_contact_on_link_4_is_ambiguous_and_its_set_holds_the_truth(panda):
    points, normals, jacobians_T, _, torque = _synthetic(panda, 3, 500)
    found = isolate(points, normals, jacobians_T, torque, np.full(4, 0.01))
    assert found.ambiguous and found.spread_m > 0.02 and len(found.candidates_W) > 1
    assert np.min(np.linalg.norm(found.candidates_W - points[500], axis=1)) < 1e-9


def test_the_unconstrained_bound_is_below_the_cones_residual(panda):
    """The search's stopping rule rests on it: every candidate's free least-squares residual is at
    most its residual in the cone."""
    points, normals, jacobians_T, _, torque = _synthetic(panda, 3, 500)
    weights = np.full(4, 0.01)
    bounds = unconstrained_residuals(jacobians_T, torque, weights)
    for i in range(0, len(points), 97):
        assert bounds[i] <= fit_force_in_cone(jacobians_T[i], torque, cone_edges(normals[i], 0.5), weights)[1] + 1e-9



def test_a_point_between_the_coarse_samples_is_refined_on_the_fine_ones(panda):
    """A contact on link 7 at a sample of the 2.5 mm surface: the 1 cm search's best sample lies
    a few millimetres off it; the refinement around that sample finds it."""
    dynamics, surfaces = panda
    fine = link_surfaces("panda", 0.0025)
    points, normals, jacobians_T = point_jacobians_T(dynamics, POSE_RAD, 6, *fine[6])
    coarse_points, coarse_normals, coarse_J = point_jacobians_T(dynamics, POSE_RAD, 6, *surfaces[6])
    # the fine sample furthest from any coarse one, among the first 4000
    gaps = np.array([np.min(np.linalg.norm(coarse_points - p, axis=1)) for p in points[:4000]])
    index = int(np.argmax(gaps))
    force = -15.0 * normals[index]
    torque = jacobians_T[index] @ force
    coarse = isolate(coarse_points, coarse_normals, coarse_J, torque, np.full(7, 0.01))
    assert not coarse.ambiguous and np.linalg.norm(coarse.point_W - points[index]) > 0.003
    point, normal, found_force, residual = refine_point(dynamics, POSE_RAD, 6, *fine[6], coarse.point_W, torque, np.full(7, 0.01), 0.5, 0.015)
    assert np.linalg.norm(point - points[index]) < 1e-9 and residual <= coarse.residual
    np.testing.assert_allclose(found_force, force, atol=0.05)
    assert refine_point(dynamics, POSE_RAD, 6, *fine[6], coarse.point_W + 1.0, torque, np.full(7, 0.01), 0.5, 0.015) is None
