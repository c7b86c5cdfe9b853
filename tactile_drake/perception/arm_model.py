"""A model of the arm for perception and control: gravity torque, mass matrix, kinematics.

It is what a real controller has: an identified model (with configurable mass and centre-of-mass
errors), evaluated at link angles that the controller itself estimates. Nothing here reads the
simulated plant.

The model gravity torque is what the torque sensors carry when nothing else loads the arm.

Seed 000 eq. (1) writes it for the planar case (joints 1 and 4) as

    tau_g1 = m2 g (L_M4 sin(theta1 + theta4) + L1 sin(theta1)) + m1 g L_M2 sin(theta1)
    tau_g4 = m2 g L_M4 sin(theta1 + theta4)

(the OCR'd text has L2 in the first line; the lever of the forearm's weight about the shoulder is
the upper arm's length L1, as the figure shows). In general it comes from a model plant by Drake's
Newton-Euler gravity forces, which `planar_gravity_torque_nm` is tested against.

The model is the arm's model plant (the arm's model file parsed into a Drake MultibodyPlant),
evaluated by default through pinocchio on a model built from that plant
(`perception/pinocchio_model.py`, which says why); `engine="drake"` evaluates the plant itself,
the reference the pinocchio path is tested and measured against.
"""

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable, SpatialInertia
from pydrake.symbolic import Expression

from tactile_drake.arms.elastic import elastic_arm, set_arm_angles
from tactile_drake.arms.parse import arm_model_plant
from tactile_drake.perception.pinocchio_model import PinocchioArmTerms, pinocchio_model

ENGINES = ("pinocchio", "drake")  # what evaluates the model plant: the first is the default
# The forearm's axis, elbow to tip, in its body frame: the frame's z axis points back from the tip
# (the tip at -L z).
FOREARM_AXIS = (0.0, 0.0, -1.0)


def planar_gravity_torque_nm(theta1, theta4, m1, m2, l1, l_m2, l_m4, g=9.81):
    """Seed 000 eq. (1), with the shoulder lever of the forearm's weight corrected to L1."""
    tau4 = m2 * g * l_m4 * np.sin(theta1 + theta4)
    tau1 = m2 * g * (l_m4 * np.sin(theta1 + theta4) + l1 * np.sin(theta1)) + m1 * g * l_m2 * np.sin(
        theta1
    )
    return tau1, tau4


def apply_model_errors(plant, context, instance, mass_scale: float, com_offset_m: float):
    """Gives every body of the arm `instance` in `context` an identified model's errors: its mass
    (and so its rotational inertia) times `mass_scale`, its centre of mass moved `com_offset_m`
    (m) along its own axis away from its joint (the body frame's -z)."""
    if mass_scale == 1.0 and com_offset_m == 0.0:
        return
    for index in plant.GetBodyIndices(instance):
        body = plant.get_body(index)
        M = body.CalcSpatialInertiaInBodyFrame(context)
        com = M.get_com() + np.array([0.0, 0.0, -com_offset_m])
        central = M.Shift(M.get_com()).CalcRotationalInertia()
        body.SetSpatialInertiaInBodyFrame(context, SpatialInertia.MakeFromCentralInertia(M.get_mass() * mass_scale, com, central * mass_scale))


class DrakeArmTerms:
    """The link side's rigid-arm terms evaluated on the model plant itself (link angles in rad,
    rates in rad/s; the motors' angles follow the links', their rates are 0), and the line of
    `axis` (a unit vector in `body`'s frame) from the body's origin, with the interface of
    `PinocchioArmTerms`. Unchanged values leave the context alone, so that Drake's caches
    (poses, Jacobians, the mass matrix) still hold. (The comparison is of the values' bytes:
    np.array_equal costs more than the rest of a cached call.)"""

    def __init__(self, plant, context, arm, body, axis):
        self._plant, self._context, self._arm, self._body = plant, context, arm, body
        self._axis = np.asarray(axis, dtype=float)
        self._v = np.zeros(plant.num_velocities())
        self._zero_v = np.zeros(arm.num_joints)
        self._q_set = None  # the bytes of the link angles the context holds
        self._v_set = self._zero_v.tobytes()  # and of the link rates

    def _set(self, q, v=None):
        if q.tobytes() != self._q_set:
            set_arm_angles(self._plant, self._context, self._arm, q)
            self._q_set = q.tobytes()
        v = self._zero_v if v is None else v
        if v.tobytes() != self._v_set:
            self._v[self._arm.link_v] = v
            self._plant.SetVelocities(self._context, self._v)
            self._v_set = v.tobytes()

    def torque_nm(self, q) -> np.ndarray:
        self._set(q)
        # Drake's tau_g is the generalized force of gravity; the spring must supply -tau_g.
        return -self._plant.CalcGravityGeneralizedForces(self._context)[self._arm.link_v]

    def mass_matrix(self, q) -> np.ndarray:
        self._set(q)
        link = self._arm.link_v
        return self._plant.CalcMassMatrix(self._context)[np.ix_(link, link)]

    def coriolis_torque_nm(self, q, v) -> np.ndarray:
        self._set(q, v)
        return self._plant.CalcBiasTerm(self._context)[self._arm.link_v]

    def axis_terms(self, q):
        self._set(q)
        X = self._body.EvalPoseInWorld(self._context)
        world = self._plant.world_frame()
        jacobians = [
            self._plant.CalcJacobianTranslationalVelocity(self._context, JacobianWrtVariable.kV, self._body.body_frame(), d * self._axis, world, world)[:, self._arm.link_v]
            for d in (0.0, 1.0)
        ]
        return X.translation().copy(), X.rotation().matrix() @ self._axis, jacobians[0], jacobians[1] - jacobians[0]


class ArmModel:
    """The link side of a model of the arm (its rigid-arm dynamics and kinematics).

    Args:
        arm_name: which arm to model.
        mass_scale: multiplies every link's mass (an identified model's error); 1 is exact.
        com_offset_m: moves every link's centre of mass this far along the link's own axis,
            away from its joint (an identified model's error); 0 is exact.
        engine: what evaluates the model (`ENGINES`): pinocchio, or the Drake plant itself.
    """

    def __init__(self, arm_name: str = "tsetserukou", mass_scale: float = 1.0, com_offset_m: float = 0.0, engine: str = "pinocchio"):
        plant, instance = arm_model_plant(arm_name)
        self._plant = plant  # the model plant, the one source of the model
        self._arm = elastic_arm(plant, instance)
        context = plant.CreateDefaultContext()
        apply_model_errors(plant, context, instance, mass_scale, com_offset_m)
        self._context = context  # the model's parameters (its errors included)
        if engine == "pinocchio":
            joints = [plant.GetJointByName(name, instance) for name in self._arm.description.joint_names]
            self._terms = PinocchioArmTerms(pinocchio_model(plant, context, joints), "forearm", FOREARM_AXIS)
        elif engine == "drake":
            self._terms = DrakeArmTerms(plant, context, self._arm, plant.GetBodyByName("forearm", instance), FOREARM_AXIS)
        else:
            raise ValueError(f"engine {engine!r}: one of {ENGINES}")
        self._q_set = None  # the bytes of the link angles the cached results are at (see _at)
        self._q = None  # and those angles
        self._at_q = {}  # results that depend on those angles alone, until they change

    @property
    def arm(self):
        return self._arm

    def _at(self, link_angles_rad) -> dict:
        """The cache of results at these angles (emptied when they differ from the last): several
        systems evaluate one model at the same angles in a tick. (The comparison is of the
        values' bytes: np.array_equal costs more than the rest of a cached call.)"""
        q = np.asarray(link_angles_rad, dtype=float)
        key = q.tobytes()
        if key != self._q_set:
            self._q_set, self._q = key, q.copy()
            self._at_q.clear()
        return self._at_q

    def torque_nm(self, link_angles_rad) -> np.ndarray:
        """The torque each joint's sensor carries to hold the links still at these angles (N m)."""
        at = self._at(link_angles_rad)
        if "gravity" not in at:
            at["gravity"] = self._terms.torque_nm(self._q)
        return at["gravity"].copy()

    def torque_expressions(self, link_angles) -> np.ndarray:
        """`torque_nm` as symbolic expressions (pydrake.symbolic) of `link_angles` (n symbolic
        expressions, rad): the model plant's Newton-Euler gravity forces on its symbolic copy,
        with the same parameters (the model's errors), for a SymbolicVectorSystem to evaluate in
        C++. Their values agree with `torque_nm`'s to rounding (1e-15 N m)."""
        plant = self._plant.ToSymbolic()
        context = plant.CreateDefaultContext()
        context.SetTimeStateAndParametersFrom(self._context)
        q = np.array([Expression(0.0)] * plant.num_positions(), dtype=object)
        q[self._arm.link_q] = link_angles
        q[self._arm.motor_q] = link_angles  # as `set_arm_angles`: the motors follow the links
        plant.SetPositions(context, q)
        return -plant.CalcGravityGeneralizedForces(context)[self._arm.link_v]

    def mass_matrix(self, link_angles_rad) -> np.ndarray:
        """M(q) of the links (kg m^2; the motors' block is separate: see the model file)."""
        at = self._at(link_angles_rad)
        if "mass" not in at:
            at["mass"] = self._terms.mass_matrix(self._q)
        return at["mass"].copy()

    def coriolis_torque_nm(self, link_angles_rad, link_velocities_rad_per_s) -> np.ndarray:
        """C(q, v) v of the links (N m; Drake's bias term, without gravity)."""
        self._at(link_angles_rad)
        return self._terms.coriolis_torque_nm(self._q, np.asarray(link_velocities_rad_per_s, dtype=float))

    def _forearm_at_q(self):
        """At the cached angles: the elbow's position (m), the forearm's axis direction (elbow to
        tip, a unit vector) and the translational Jacobians of the axis point at the elbow and
        of a point's move along the axis (per m), computed once per set of angles. A point's
        Jacobian is linear in its place in the body, so every point's follows from these two
        (`forearm_point_jacobian`)."""
        if "forearm" not in self._at_q:
            self._at_q["forearm"] = self._terms.axis_terms(self._q)
        return self._at_q["forearm"]

    def forearm_line_m(self, link_angles_rad):
        """The forearm's axis in the world: (elbow, tip) positions (m), as seed 000 eqs. (8), (7)."""
        self._at(link_angles_rad)
        elbow, axis, _, _ = self._forearm_at_q()
        return elbow.copy(), elbow + self._arm.params.forearm_length_m * axis

    def forearm_point_jacobian(self, link_angles_rad, distance_from_elbow_m):
        """The point on the forearm's axis at this distance (m) from the elbow, in the world, and
        its translational Jacobian with respect to the link angles (3 x n, m/rad)."""
        self._at(link_angles_rad)
        elbow, axis, J0, dJ = self._forearm_at_q()
        d = float(distance_from_elbow_m)
        return elbow + d * axis, J0 + d * dJ

