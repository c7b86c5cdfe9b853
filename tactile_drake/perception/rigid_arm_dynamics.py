"""A rigid arm's joint-space dynamics as an observer's model of it: M(q), C(q, v)^T v and g(q),
through pinocchio, on a model plant parsed from the arm's model file (any arm of the registry),
its links' masses and centres of mass off by stated fractions where asked: the model error a real
arm's controller has.

The per-link gravity torques g_l(q) (each link's body's weight alone) bound what such an error does to
an observer at rest (`perception.rigid_momentum_observer.model_error_bound_nm`).
"""

import numpy as np
import pinocchio as pin
from pydrake.multibody.tree import SpatialInertia, UnitInertia

from tactile_drake.arms import arm_description
from tactile_drake.arms.parse import arm_model_plant
from tactile_drake.perception.pinocchio_model import pinocchio_model


def with_inertial_error(inertia: SpatialInertia, mass_error: float, com_error: float) -> SpatialInertia:
    """A body's spatial inertia (about its origin, in its frame) with its mass off by the fraction
    `mass_error`, its centre of mass's distance from the body's origin off by `com_error` (along
    the same direction) and its rotational inertia about the centre of mass scaled with the mass
    (a density error)."""
    mass = inertia.get_mass() * (1.0 + mass_error)
    com = inertia.get_com() * (1.0 + com_error)
    central = inertia.Shift(inertia.get_com()).CalcRotationalInertia().CopyToFullMatrix3() * (1.0 + mass_error)
    unit_central = central / mass
    unit = UnitInertia(*np.diag(unit_central), unit_central[0, 1], unit_central[0, 2], unit_central[1, 2])
    return SpatialInertia(mass, np.zeros(3), unit).Shift(-com)


def per_joint_fractions(fractions, n: int, key: str) -> np.ndarray:
    """Model-error fractions, one per joint (n), or none (empty: zeros); ValueError naming `key`
    for another count."""
    if len(fractions) not in (0, n):
        raise ValueError(f"{key}: one fraction per joint ({n}), got {len(fractions)}")
    return np.asarray(fractions, dtype=float) if len(fractions) else np.zeros(n)


class RigidArmDynamics:
    """The model of the rigid arm `arm_name`.

    Args:
        arm_name: an arm of `tactile_drake.arms` with rigid joints.
        mass_error, com_error: per joint, base to tip, the fraction by which the mass and the
            centre of mass (from its body's origin) of the link that joint moves are off (+0.1:
            10 % heavier, or 10 % further out); empty: the model file's. Bodies welded to a link
            keep theirs.
    """

    def __init__(self, arm_name: str, mass_error=(), com_error=()):
        description = arm_description(arm_name)
        if description.elastic is not None:
            raise ValueError(f"arm {arm_name} has elastic joints: RigidArmDynamics models rigid ones")
        plant, instance = arm_model_plant(arm_name)
        context = plant.CreateDefaultContext()
        joints = [plant.GetJointByName(name, instance) for name in description.joint_names]
        n = len(joints)
        mass_error, com_error = per_joint_fractions(mass_error, n, "mass_error"), per_joint_fractions(com_error, n, "com_error")
        for joint, e_m, e_c in zip(joints, mass_error, com_error):
            body = joint.child_body()
            body.SetSpatialInertiaInBodyFrame(context, with_inertial_error(body.CalcSpatialInertiaInBodyFrame(context), e_m, e_c))
        self.num_joints = n
        self.link_bodies = tuple(joint.child_body().name() for joint in joints)
        self._model = pinocchio_model(plant, context, joints)
        self._data = self._model.createData()
        self._link_frames = tuple(self._model.getFrameId(name) for name in self.link_bodies)
        # One model per link holding that link's body alone (every other body of the plant
        # weightless, the bodies welded to it too): g_l(q), what that link's error acts on.
        self._link_models = []
        bodies = [plant.get_body(index) for index in plant.GetBodyIndices(instance)]
        for joint in joints:
            alone = plant.CreateDefaultContext()
            for body in bodies:
                inertia = body.CalcSpatialInertiaInBodyFrame(context) if body.index() == joint.child_body().index() else SpatialInertia.Zero()
                body.SetSpatialInertiaInBodyFrame(alone, inertia)
            model = pinocchio_model(plant, alone, joints)
            self._link_models.append((model, model.createData()))

    @property
    def model(self) -> pin.Model:
        return self._model

    def terms(self, q_rad, v_rad_per_s):
        """(M (n x n), C(q, v)^T v (n), g(q) (n)) at joint angles `q_rad` and rates `v_rad_per_s`:
        H q'' + C v + g = tau with pinocchio's C, for which M' = C + C^T; g is the torque that
        holds the arm against gravity (N m)."""
        model, data = self._model, self._data
        q, v = np.asarray(q_rad, dtype=float), np.asarray(v_rad_per_s, dtype=float)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        C = pin.computeCoriolisMatrix(model, data, q, v)
        g = pin.computeGeneralizedGravity(model, data, q)
        return M, C.T @ v, np.array(g)

    def link_pose_and_jacobian(self, q_rad, link: int):
        """(R_WL (3 x 3), p_WL (3), J (6 x n)) of link `link` (0-based) at `q_rad`: its body frame's
        pose in the world and the Jacobian of that frame's origin, [angular; translational] rows
        in world-aligned axes (pinocchio's LOCAL_WORLD_ALIGNED)."""
        model, data = self._model, self._data
        q = np.asarray(q_rad, dtype=float)
        frame = self._link_frames[link]
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        J = pin.computeFrameJacobian(model, data, q, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        X = data.oMf[frame]
        return np.array(X.rotation), np.array(X.translation), np.vstack([J[3:], J[:3]])

    def inverse_dynamics_by_link_nm(self, q_rad, v_rad_per_s, a_rad_per_s2) -> np.ndarray:
        """(n links, n joints): row l is the torque that moves link l's body alone at `q_rad`,
        `v_rad_per_s`, `a_rad_per_s2` against gravity (its share of M q'' + C v + g; the bodies
        welded to it apart, as `gravity_by_link_nm`); at rest, `gravity_by_link_nm`."""
        q, v, a = (np.asarray(x, dtype=float) for x in (q_rad, v_rad_per_s, a_rad_per_s2))
        return np.array([pin.rnea(model, data, q, v, a) for model, data in self._link_models])

    def gravity_by_link_nm(self, q_rad) -> np.ndarray:
        """(n links, n joints): row l is the torque that holds the weight of link l's body alone at
        `q_rad` (the bodies welded to it apart: a hand on the last link keeps its own model); the
        rows and the welded bodies' torques sum to g(q)."""
        q = np.asarray(q_rad, dtype=float)
        return np.array([pin.computeGeneralizedGravity(model, data, q) for model, data in self._link_models])
