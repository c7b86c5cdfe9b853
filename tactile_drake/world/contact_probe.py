"""A direct probe of hydroelastic contact stiffness: the forearm pressed into an object's face.

This is how the library *defines* an object's stiffness (the truth that estimators are scored
against): the forearm, a rigid cylinder exactly like the arm's (radius 0.030 m, the same mesh
resolution), is placed across a flat face of the object at a chosen penetration, and Drake's own
hydroelastic model gives the normal force. Hydroelastic force is not linear in penetration (for a
cylinder on a face F ~ delta^1.5), so the stiffness is the *secant* stiffness between the two force
levels of the stiffness window (`STIFFNESS_WINDOW_N`):

    k = (F_hi - F_lo) / (delta(F_hi) - delta(F_lo))

where delta(F) is the object's deformation (the probe is rigid) at normal force F. The probe is
quasi-static: a continuous-time plant's contact results at zero velocity, so dissipation plays no
part.
"""

import dataclasses

import numpy as np
from pydrake.geometry import (
    AddCompliantHydroelasticProperties,
    AddRigidHydroelasticProperties,
    Box,
    Cylinder,
    ProximityProperties,
    Sphere,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, ContactModel
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.framework import DiagramBuilder
from scipy.optimize import brentq

# The two normal-force levels between which stiffness is defined, in newtons. They are the forces
# that the stiffness estimator's two torque levels give at mid-forearm (0.12 m from the elbow):
# 0.12 and 0.36 Nm, well above the elbow sensor's noise and quantisation (about 0.002 Nm) and
# inside the contact-force budget of the avoidance task (10 N).
STIFFNESS_WINDOW_N = (1.0, 3.0)

# The arm's forearm as a probe (seed 000: circumference 0.189 m; models/tsetserukou/*.sdf).
FOREARM_RADIUS_M = 0.030
FOREARM_LENGTH_M = 0.241
FOREARM_MESH_RESOLUTION_M = 0.002

# The reference block on which a material's stiffness is defined: the forearm lies across the
# block's top face along its 0.10 m side, so 0.10 m of forearm is in contact.
REFERENCE_BLOCK_SIZE_M = (0.20, 0.10, 0.20)

_MAX_PROBE_DEPTH_M = 0.045


def shape_depth_m(shape: str, size_m) -> float:
    """The distance over which Drake's pressure field of a compliant shape rises from 0 to E.

    Drake's compliant box, cylinder and sphere have pressure p = E * d / depth, with d the distance
    to the surface and depth the smallest half-extent (box: min(size)/2, cylinder: min(r, l/2),
    sphere: r); measured in tests/test_materials.py. Setting E = G * depth gives every object of a
    material the same pressure gradient G, so that stiffness belongs to the material, not the size.
    """
    if shape == "box":
        return min(size_m) / 2.0
    if shape == "cylinder":
        return min(size_m[0], size_m[1] / 2.0)
    if shape == "sphere":
        return size_m[0]
    raise ValueError(f"unknown shape {shape!r}; expected box, cylinder or sphere")


def make_shape(shape: str, size_m):
    """The Drake geometry of a scenario shape (box [x, y, z], cylinder [r, l], sphere [r])."""
    if shape == "box":
        return Box(*size_m)
    if shape == "cylinder":
        return Cylinder(size_m[0], size_m[1])
    if shape == "sphere":
        return Sphere(size_m[0])
    raise ValueError(f"unknown shape {shape!r}; expected box, cylinder or sphere")


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def probe_rotation(normal, probe_axis, tip: bool = False) -> RotationMatrix:
    """R_WP, the probe's orientation: z along the forearm's axis (from the end toward the
    elbow), x the face's outward normal across it. With the side on the face the axis is made
    perpendicular to the normal; with the tip the axis stays as it is (the forearm's real slant)
    and x is the normal's part across it, any direction across when the push is along the axis."""
    n = _unit(normal)
    a = np.asarray(probe_axis, dtype=float)
    if tip:
        z = _unit(a)
        x = n - n.dot(z) * z
        if np.linalg.norm(x) < 1e-9:
            x = np.cross(z, [0.0, 1.0, 0.0])
        x = _unit(x)
    else:
        x = n
        z = _unit(a - a.dot(n) * n)
    return RotationMatrix(np.column_stack([x, np.cross(z, x), z]))


def _register_forearm(plant, body, tip: bool) -> None:
    """The probe's rigid geometry on `body`: the forearm's side centred on the origin, or, with
    `tip`, its rounded end (a sphere of its radius) at the origin and the side reaching back from
    there along +z, which a soft object wraps round once the tip has sunk in."""
    rigid = ProximityProperties()
    AddRigidHydroelasticProperties(FOREARM_MESH_RESOLUTION_M, rigid)
    side = RigidTransform()
    if tip:
        plant.RegisterCollisionGeometry(body, RigidTransform(), Sphere(FOREARM_RADIUS_M), "tip", rigid)
        side = RigidTransform([0.0, 0.0, FOREARM_LENGTH_M / 2.0])
    plant.RegisterCollisionGeometry(body, side, Cylinder(FOREARM_RADIUS_M, FOREARM_LENGTH_M), "forearm", rigid)


@dataclasses.dataclass(frozen=True)
class ProbeResult:
    stiffness_n_per_m: float  # secant stiffness over STIFFNESS_WINDOW_N
    deformation_lo_m: float  # object deformation at the lower force level
    deformation_hi_m: float  # object deformation at the higher force level


class ContactProbe:
    """The forearm probe against one compliant object, posed at the world origin.

    Args:
        shape, size_m: the object, as in the scenario schema.
        hydroelastic_modulus_pa: Drake's hydroelastic modulus E of the object.
        surface_point_m: a point on the object's face, in the object's frame.
        normal: the face's outward unit normal, in the object's frame.
        probe_axis: the forearm's axis, perpendicular to `normal`.
        max_depth_m: how deep below `surface_point_m` the force search goes.
        tip: probe with the forearm's end, its rounded tip at `surface_point_m` (a sphere of its
            radius) and its side behind it along `probe_axis`, instead of with its side.
        resolution_hint_m: the object's hydroelastic mesh resolution (a placed object's own).
    """

    def __init__(
        self,
        shape: str,
        size_m,
        hydroelastic_modulus_pa: float,
        surface_point_m,
        normal,
        probe_axis,
        max_depth_m: float = _MAX_PROBE_DEPTH_M,
        tip: bool = False,
        resolution_hint_m: float = 0.01,
    ):
        builder = DiagramBuilder()
        plant, _ = AddMultibodyPlantSceneGraph(builder, 0.0)
        plant.set_contact_model(ContactModel.kHydroelastic)
        compliant = ProximityProperties()
        AddCompliantHydroelasticProperties(resolution_hint_m, hydroelastic_modulus_pa, compliant)
        plant.RegisterCollisionGeometry(
            plant.world_body(), RigidTransform(), make_shape(shape, size_m), "object", compliant
        )
        self._body = plant.AddRigidBody(
            "probe",
            SpatialInertia.SolidCylinderWithMass(
                1.0, FOREARM_RADIUS_M, FOREARM_LENGTH_M, [0.0, 0.0, 1.0]
            ),
        )
        _register_forearm(plant, self._body, tip)
        plant.Finalize()
        self._plant = plant
        self._diagram = builder.Build()
        self._context = plant.GetMyContextFromRoot(self._diagram.CreateDefaultContext())
        self._normal = _unit(normal)
        self._R = probe_rotation(normal, probe_axis, tip)
        self._surface_point = np.asarray(surface_point_m, dtype=float)
        self._max_depth_m = max_depth_m

    def normal_force_n(self, deformation_m: float) -> float:
        """Normal contact force on the probe at the given penetration of the object's face."""
        centre = self._surface_point + (FOREARM_RADIUS_M - deformation_m) * self._normal
        self._plant.SetFreeBodyPose(self._context, self._body, RigidTransform(self._R, centre))
        results = self._plant.get_contact_results_output_port().Eval(self._context)
        force = np.zeros(3)
        for i in range(results.num_hydroelastic_contacts()):
            force += results.hydroelastic_contact_info(i).F_Ac_W().translational()
        return abs(float(force.dot(self._normal)))

    def deformation_at_m(self, force_n: float, step_m: float = 0.001) -> float:
        """The first penetration at which the normal force reaches `force_n`: a scan in `step_m`
        steps brackets it (past a small object's middle the force falls again), then a root
        search refines it."""
        if self.normal_force_n(0.0) > force_n:
            raise ValueError("the probe starts inside the object")
        previous = 0.0
        for depth in np.arange(step_m, self._max_depth_m + step_m / 2, step_m):
            if self.normal_force_n(depth) >= force_n:
                return brentq(lambda d: self.normal_force_n(d) - force_n, previous, depth, xtol=1e-13)
            previous = depth
        raise ValueError(
            f"the object is too soft: {force_n} N is not reached within "
            f"{self._max_depth_m * 1000:.0f} mm of penetration"
        )

    def secant_stiffness(self, window_n=STIFFNESS_WINDOW_N) -> ProbeResult:
        """The secant stiffness between the two force levels of `window_n`."""
        lo, hi = (self.deformation_at_m(f) for f in window_n)
        return ProbeResult((window_n[1] - window_n[0]) / (hi - lo), lo, hi)


def reference_block_stiffness_n_per_m(pressure_gradient_pa_per_m: float) -> float:
    """The probe-measured stiffness of the reference block of a material with gradient G."""
    size = REFERENCE_BLOCK_SIZE_M
    probe = ContactProbe(
        "box",
        size,
        pressure_gradient_pa_per_m * shape_depth_m("box", size),
        surface_point_m=[0.0, 0.0, size[2] / 2.0],
        normal=[0.0, 0.0, 1.0],
        probe_axis=[0.0, 1.0, 0.0],
    )
    return probe.secant_stiffness().stiffness_n_per_m
