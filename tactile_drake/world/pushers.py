"""Pushing bodies: compliant spheres that the world drives into an arm at chosen links, points and
times, each on a prismatic joint along its push, under a soft position loop (Drake's C++ systems),
so that the force a push reaches is set by the loop's spring: about its stiffness times how far
its target lies past the arm's surface.

A pusher's line runs through its point along the push's direction (world frame, the arm at its
start pose). Where that line enters the pushed link's collision surface (`surface_entry_m`, from
Drake's signed distances at the start pose) the push meets the arm. The pusher parks `approach_m`
before that entry, drives in over `ramp_s` to a target `press_m` past it, holds, and goes back. Everything here is the world's: the
arm's perception never reads it (the pushers' states are not sensors).
"""

import dataclasses

import numpy as np
from pydrake.geometry import Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.tree import FixedOffsetFrame, PrismaticJoint, SpatialInertia, UnitInertia
from pydrake.trajectories import PiecewisePolynomial

from tactile_drake.world.materials import material_by_name
from tactile_drake.world.objects import compliant_properties

PUSHER_MASS_KG = 0.05
PUSHER_STIFFNESS_N_PER_M = 500.0  # the position loop's spring by default: 10 N 2 cm past the surface
PUSHER_DAMPING_RATIO = 1.0


@dataclasses.dataclass(frozen=True)
class Push:
    """One push: on `link` at `point_L` (m, the link's frame), along `direction_W` (unit, world),
    from `start_s` for `duration_s` (the ramps in and out included)."""

    name: str
    link: str
    point_L: np.ndarray
    direction_W: np.ndarray
    start_s: float
    duration_s: float
    press_m: float
    approach_m: float
    ramp_s: float
    radius_m: float
    material: str
    stiffness_n_per_m: float = PUSHER_STIFFNESS_N_PER_M  # its position loop's spring (N/m)


@dataclasses.dataclass(frozen=True)
class PlacedPusher:
    push: Push
    instance: object  # its model instance
    joint: object  # PrismaticJoint
    park_W: np.ndarray  # where its centre parks (m, world), its surface approach_m before the entry
    body_index: object


def surface_entry_m(signed_distance, point_W, direction_W, reach_m: float = 0.15, step_m: float = 0.0005) -> float:
    """Where a push's line enters the link's surface, as s along -direction from `point_W` (m; the
    entry is point - s direction): the outermost s in [-reach, reach] at which the line is inside
    (`signed_distance(p) <= 0`, p in the world), found on a grid of `step_m` and refined by
    bisection to 1e-6 m. ValueError where the line misses the link."""
    direction = np.asarray(direction_W, dtype=float) / np.linalg.norm(direction_W)
    s = np.arange(-reach_m, reach_m + step_m / 2, step_m)
    inside = np.array([signed_distance(point_W - direction * x) <= 0.0 for x in s])
    if not inside.any():
        raise ValueError(f"the push's line through {np.round(point_W, 3).tolist()} along {np.round(direction, 3).tolist()} misses the link within {reach_m} m")
    k = int(np.flatnonzero(inside)[-1])
    if k == len(s) - 1:
        return float(s[-1])
    low, high = s[k], s[k + 1]  # inside at low, outside at high
    while high - low > 1e-6:
        mid = 0.5 * (low + high)
        low, high = (mid, high) if signed_distance(point_W - direction * mid) <= 0.0 else (low, mid)
    return float(low)


def add_pusher(plant, push: Push, entry_W, resolution_hint_m: float) -> PlacedPusher:
    """A pusher's sphere on a prismatic joint from the world along its push, parked so that its
    surface lies `approach_m` before `entry_W` (m, world: where its line enters the link). Before
    Finalize."""
    direction = np.asarray(push.direction_W, dtype=float)
    direction = direction / np.linalg.norm(direction)
    park = np.asarray(entry_W, dtype=float) - direction * (push.approach_m + push.radius_m)
    instance = plant.AddModelInstance(push.name)
    inertia = SpatialInertia(PUSHER_MASS_KG, np.zeros(3), UnitInertia.SolidSphere(push.radius_m))
    body = plant.AddRigidBody(push.name, instance, inertia)
    frame = plant.AddFrame(FixedOffsetFrame(f"{push.name}_park", plant.world_frame(), RigidTransform(park)))
    joint = plant.AddJoint(PrismaticJoint(f"{push.name}_slide", frame, body.body_frame(), direction))
    plant.AddJointActuator(f"{push.name}_drive", joint)
    material = material_by_name(push.material)
    props, _ = compliant_properties(material, "sphere", [push.radius_m], resolution_hint_m)  # as any object's
    plant.RegisterCollisionGeometry(body, RigidTransform(), Sphere(push.radius_m), f"{push.name}_sphere", props)
    plant.RegisterVisualGeometry(body, RigidTransform(), Sphere(push.radius_m), f"{push.name}_visual", np.asarray(material.rgba))
    return PlacedPusher(push, instance, joint, park, body.index())


def pusher_target_m(push: Push) -> PiecewisePolynomial:
    """The pusher's target along its slide (m from its park): 0 until its start, a shape-preserving
    cubic ramp over `ramp_s` to approach + press (`press_m` past the link's surface), held, and
    back by the end of its duration."""
    travel = push.approach_m + push.press_m
    t0, t1 = push.start_s, push.start_s + push.ramp_s
    t3 = push.start_s + push.duration_s
    t2 = t3 - push.ramp_s
    times = [0.0, t0, t1, t2, t3, t3 + 1.0]
    values = np.array([[0.0, 0.0, travel, travel, 0.0, 0.0]])
    return PiecewisePolynomial.CubicShapePreserving(times, values, zero_end_point_derivatives=True)


def pusher_gains(push: Push):
    """(K, D, gravity feed-forward mass): the loop's spring (N/m, the push's), its damping (critical
    for the pusher's own mass, N s/m) and the mass whose weight it carries (kg). Held in place
    against the arm, the pusher is an object as stiff as that spring in series with its sphere."""
    K = float(push.stiffness_n_per_m)
    return K, 2.0 * PUSHER_DAMPING_RATIO * np.sqrt(K * PUSHER_MASS_KG), PUSHER_MASS_KG
