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
"""

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable, SpatialInertia

from tactile_drake.arms.elastic import elastic_arm, set_arm_angles
from tactile_drake.arms.parse import arm_model_plant


def planar_gravity_torque_nm(theta1, theta4, m1, m2, l1, l_m2, l_m4, g=9.81):
    """Seed 000 eq. (1), with the shoulder lever of the forearm's weight corrected to L1."""
    tau4 = m2 * g * l_m4 * np.sin(theta1 + theta4)
    tau1 = m2 * g * (l_m4 * np.sin(theta1 + theta4) + l1 * np.sin(theta1)) + m1 * g * l_m2 * np.sin(
        theta1
    )
    return tau1, tau4


class ArmModel:
    """The link side of a model of the arm (its rigid-arm dynamics and kinematics).

    Args:
        arm_name: which arm to model.
        mass_scale: multiplies every link's mass (an identified model's error); 1 is exact.
        com_offset_m: moves every link's centre of mass this far along the link's own axis,
            away from its joint (an identified model's error); 0 is exact.
    """

    def __init__(self, arm_name: str = "tsetserukou", mass_scale: float = 1.0, com_offset_m: float = 0.0):
        plant, instance = arm_model_plant(arm_name)
        self._plant = plant
        self._arm = elastic_arm(plant, instance)
        self._context = plant.CreateDefaultContext()
        for index in plant.GetBodyIndices(instance):
            body = plant.get_body(index)
            if mass_scale != 1.0 or com_offset_m != 0.0:
                M = body.CalcSpatialInertiaInBodyFrame(self._context)
                com = M.get_com() + np.array([0.0, 0.0, -com_offset_m])
                central = M.Shift(M.get_com()).CalcRotationalInertia()
                body.SetSpatialInertiaInBodyFrame(
                    self._context,
                    SpatialInertia.MakeFromCentralInertia(M.get_mass() * mass_scale, com, central * mass_scale),
                )
        self._forearm = plant.GetBodyByName("forearm", instance)
        self._v = np.zeros(plant.num_velocities())
        self._zero_v = np.zeros(self._arm.num_joints)
        self._q_set = None  # the bytes of the link angles the context holds (see _set)
        self._v_set = self._zero_v.tobytes()  # and of the link rates
        self._at_q = {}  # results that depend on those angles alone, until they change

    @property
    def arm(self):
        return self._arm

    def _set(self, link_angles_rad, link_velocities_rad_per_s=None):
        """Puts the model at these angles and rates (0 if None). Unchanged values leave the
        context alone, so that Drake's caches (poses, Jacobians, the mass matrix) still hold:
        several systems evaluate one model at the same angles in a tick. (The comparison is of
        the values' bytes: np.array_equal costs more than the rest of a cached call.)"""
        q = np.asarray(link_angles_rad, dtype=float)
        key = q.tobytes()
        if key != self._q_set:
            set_arm_angles(self._plant, self._context, self._arm, q)
            self._q_set = key
            self._at_q.clear()
        v = self._zero_v if link_velocities_rad_per_s is None else np.asarray(link_velocities_rad_per_s, dtype=float)
        key = v.tobytes()
        if key != self._v_set:
            self._v[self._arm.link_v] = v
            self._plant.SetVelocities(self._context, self._v)
            self._v_set = key

    def torque_nm(self, link_angles_rad) -> np.ndarray:
        """The torque each joint's sensor carries to hold the links still at these angles."""
        self._set(link_angles_rad)
        if "gravity" not in self._at_q:
            # Drake's tau_g is the generalized force of gravity; the spring must supply -tau_g.
            self._at_q["gravity"] = -self._plant.CalcGravityGeneralizedForces(self._context)[self._arm.link_v]
        return self._at_q["gravity"].copy()

    def mass_matrix(self, link_angles_rad) -> np.ndarray:
        """M(q) of the links (the motors' block is separate: see the model file)."""
        self._set(link_angles_rad)
        if "mass" not in self._at_q:
            link = self._arm.link_v
            self._at_q["mass"] = self._plant.CalcMassMatrix(self._context)[np.ix_(link, link)]
        return self._at_q["mass"].copy()

    def coriolis_torque_nm(self, link_angles_rad, link_velocities_rad_per_s) -> np.ndarray:
        """C(q, v) v of the links (Drake's bias term without gravity)."""
        self._set(link_angles_rad, link_velocities_rad_per_s)
        return self._plant.CalcBiasTerm(self._context)[self._arm.link_v]

    def _forearm_at_q(self):
        """At the angles set: the elbow's position, the forearm's axis direction (elbow to tip, a
        unit vector) and the translational Jacobians of the axis points 0 and 1 m from the
        elbow, computed once per set of angles. A point's Jacobian is linear in its place in the
        body, so every other point's follows from these two (`forearm_point_jacobian`)."""
        if "forearm" not in self._at_q:
            X = self._forearm.EvalPoseInWorld(self._context)
            # The forearm's frame has its z axis pointing back from the tip (the tip at -L z).
            axis = -X.rotation().matrix()[:, 2]
            jacobians = [
                self._plant.CalcJacobianTranslationalVelocity(
                    self._context,
                    JacobianWrtVariable.kV,
                    self._forearm.body_frame(),
                    [0.0, 0.0, -d],
                    self._plant.world_frame(),
                    self._plant.world_frame(),
                )[:, self._arm.link_v]
                for d in (0.0, 1.0)
            ]
            self._at_q["forearm"] = (X.translation().copy(), axis, jacobians[0], jacobians[1] - jacobians[0])
        return self._at_q["forearm"]

    def forearm_line_m(self, link_angles_rad):
        """The forearm's axis in the world: (elbow, tip) positions, as seed 000 eqs. (8), (7)."""
        self._set(link_angles_rad)
        elbow, axis, _, _ = self._forearm_at_q()
        return elbow.copy(), elbow + self._arm.params.forearm_length_m * axis

    def forearm_point_jacobian(self, link_angles_rad, distance_from_elbow_m):
        """The point on the forearm's axis at this distance from the elbow, in the world, and its
        translational Jacobian with respect to the link angles (3 x n)."""
        self._set(link_angles_rad)
        elbow, axis, J0, dJ = self._forearm_at_q()
        d = float(distance_from_elbow_m)
        return elbow + d * axis, J0 + d * dJ
