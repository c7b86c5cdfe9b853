"""An arm's rigid-body model in pinocchio, built from its Drake model plant, and its evaluation.

Why pinocchio: the arm model is evaluated by several perception and control systems at every
1 ms tick (gravity torque, mass matrix, Coriolis torque, the forearm's pose and Jacobian), and
pydrake's per-call cost (a context to set, its caches to invalidate, a binding per query) is most
of what that costs; pinocchio's algorithms on a model of the same chain take the tick's bundle in
about a fifth of the time (`tactile-drake bench arm-model` measures both side by side), the two
agreeing to rounding. pinocchio is a maintained library, and the model is not a second model of
the arm: `pinocchio_model` reads it from the Drake plant that the arm's model file was parsed into
(joint poses, axes, the bodies' spatial inertias as a context holds them, so that a model's
deliberate mass and centre-of-mass errors carry over), so every arm of the registry converts the
same way, and the model file stays the one source.

Conventions, those of Drake: a joint k of the chain turns its child body's joint frame M about the
axis in its parent's joint frame F by its angle q_k; pinocchio's joint k is that frame M, which
carries the child body (and whatever is welded to it) at the pose X_MC, and whose placement in
the parent joint's frame is that of F. Units are SI: m, kg, kg m^2, rad, N m.
"""

import numpy as np
import pinocchio as pin
from pydrake.math import RigidTransform
from pydrake.multibody.tree import BodyIndex


def se3(X: RigidTransform) -> pin.SE3:
    """A Drake rigid transform as a pinocchio SE3 (the same pose, rotation and translation in m)."""
    return pin.SE3(X.rotation().matrix(), X.translation())


def pin_inertia(M) -> pin.Inertia:
    """A Drake SpatialInertia about a body's origin, in its frame, as a pinocchio Inertia: mass
    (kg), centre of mass (m) and rotational inertia about the centre of mass (kg m^2), in the
    body's frame."""
    com = M.get_com()
    return pin.Inertia(M.get_mass(), com, M.Shift(com).CalcRotationalInertia().CopyToFullMatrix3())


def pin_joint_model(joint):
    """The pinocchio joint model of a Drake revolute or prismatic joint, on the same axis (a unit
    vector in the joint's frames F and M)."""
    if joint.type_name() == "revolute":
        return pin.JointModelRevoluteUnaligned(np.asarray(joint.revolute_axis(), dtype=float))
    if joint.type_name() == "prismatic":
        return pin.JointModelPrismaticUnaligned(np.asarray(joint.translation_axis(), dtype=float))
    raise ValueError(f"joint {joint.name()} is {joint.type_name()}: only revolute and prismatic joints convert")


def chain_anchor(plant, body, link_of_child: dict, inboard: dict):
    """Which body of the chain `body` is fixed to, through welds alone: the position in the chain
    of the joint whose child that body is (`link_of_child`: child body index -> position), -1 for
    the world, or None when a joint other than a weld (one outside the chain, as a motor's rotor
    joint) lies between. `inboard`: body index -> the plant's joint whose child it is."""
    while body.index() not in link_of_child:
        if body.index() == plant.world_body().index():
            return -1
        joint = inboard.get(body.index())
        if joint is None or joint.type_name() != "weld":
            return None
        body = joint.parent_body()
    return link_of_child[body.index()]


def pinocchio_model(plant, context, joints) -> pin.Model:
    """The pinocchio model of the chain of `joints` of a finalized Drake `plant`, its bodies'
    inertias and its frames' poses as `context` holds them.

    `joints` are the chain's joints in the order of q (revolute or prismatic, each one's parent
    body fixed to the world or, through welds only, to the child of a joint before it in the
    list). The model's q and v are the joints' coordinates in that order, and nothing else of the
    plant moves in it: the joints outside the list (an elastic arm's motor joints and their
    rotors) are left out, with the bodies they carry; a body welded to a link is lumped into its
    link. Each link body (and each body welded to one) is a frame named as the body, at the
    body's frame; the gravity is the plant's. The reflected inertia of a joint's actuator
    (Drake's rotor inertia times gear ratio squared) is the joint's armature, which pinocchio's
    mass matrix adds as Drake's does.
    """
    link_of_child = {joint.child_body().index(): k for k, joint in enumerate(joints)}
    inboard = {plant.get_joint(i).child_body().index(): plant.get_joint(i) for i in plant.GetJointIndices()}
    anchors = {}  # chain position -> the bodies fixed to that joint's child (the child first)
    for i in range(plant.num_bodies()):
        body = plant.get_body(BodyIndex(i))
        k = chain_anchor(plant, body, link_of_child, inboard)
        if k is not None and k >= 0:
            anchors.setdefault(k, []).append(body)

    model = pin.Model()
    model.gravity = pin.Motion(np.asarray(plant.gravity_field().gravity_vector(), dtype=float), np.zeros(3))
    ids, X_MC = [], []  # each chain joint's pinocchio id, and its child body's pose in its frame M
    for k, joint in enumerate(joints):
        parent = chain_anchor(plant, joint.parent_body(), link_of_child, inboard)
        if parent is None or parent >= k:
            raise ValueError(f"joint {joint.name()}: its parent body is fixed neither to the world nor to a link of a joint before it")
        X_PF = joint.frame_on_parent().CalcPoseInBodyFrame(context)
        X_AP = _pose_in(plant, context, joint.parent_body(), joints[parent].child_body() if parent >= 0 else None)
        X_placement = X_AP @ X_PF if parent < 0 else X_MC[parent] @ X_AP @ X_PF
        joint_id = model.addJoint(ids[parent] if parent >= 0 else 0, pin_joint_model(joint), se3(X_placement), joint.name())
        joint_frame = model.addJointFrame(joint_id, -1)
        X_MC.append(joint.frame_on_child().CalcPoseInBodyFrame(context).inverse())
        ids.append(joint_id)
        for body in anchors.get(k, []):
            X_MB = X_MC[k] @ _pose_in(plant, context, body, joint.child_body())
            model.appendBodyToJoint(joint_id, pin_inertia(body.CalcSpatialInertiaInBodyFrame(context)), se3(X_MB))
            model.addBodyFrame(body.name(), joint_id, se3(X_MB), joint_frame)
        for actuator_index in plant.GetJointActuatorIndices():
            actuator = plant.get_joint_actuator(actuator_index)
            if actuator.joint().index() == joint.index():
                model.armature[model.idx_vs[joint_id]] += actuator.calc_reflected_inertia(context)
    return model


def _pose_in(plant, context, body, frame_body) -> RigidTransform:
    """The pose of `body` in `frame_body` (the world if None), two bodies fixed to each other:
    the identity for the same body, else from their poses in the world."""
    if frame_body is not None and frame_body.index() == body.index():
        return RigidTransform()
    X_WB = plant.EvalBodyPoseInWorld(context, body)
    return X_WB if frame_body is None else plant.EvalBodyPoseInWorld(context, frame_body).InvertAndCompose(X_WB)


class PinocchioArmTerms:
    """A chain's rigid-arm terms at given joint coordinates (q in rad or m, v in their rates),
    evaluated on a pinocchio model (`pinocchio_model`), and the kinematics of a line fixed in one
    of its bodies: the body's frame `frame` and the unit `axis` (in that frame) from its origin.
    Nothing is cached here: each call computes at its arguments."""

    def __init__(self, model: pin.Model, frame: str, axis):
        if not model.existFrame(frame):
            raise ValueError(f"the model has no frame {frame}")
        # A copy of the model with one frame more: the line's point 1 m along the axis.
        self._model = pin.Model(model)
        self._origin = model.getFrameId(frame)
        body = model.frames[self._origin]
        along = body.placement * pin.SE3(np.eye(3), np.asarray(axis, dtype=float))
        self._along = self._model.addFrame(pin.Frame(f"{frame}_axis_1m", body.parentJoint, self._origin, along, pin.FrameType.OP_FRAME))
        self._data = self._model.createData()
        # The same model without gravity, whose non-linear effects are C(q, v) v alone.
        self._no_gravity = pin.Model(model)
        self._no_gravity.gravity = pin.Motion.Zero()
        self._no_gravity_data = self._no_gravity.createData()
        # The flat index of each entry (i, j) of M in its upper triangle (CRBA fills that alone).
        n = model.nv
        self._symmetric = np.array([[min(i, j) * n + max(i, j) for j in range(n)] for i in range(n)])

    def torque_nm(self, q) -> np.ndarray:
        """g(q): the joint torques (N m) that hold the links still against gravity."""
        return pin.computeGeneralizedGravity(self._model, self._data, q)

    def mass_matrix(self, q) -> np.ndarray:
        """M(q) (kg m^2 for revolute joints), symmetric."""
        return pin.crba(self._model, self._data, q).take(self._symmetric)

    def coriolis_torque_nm(self, q, v) -> np.ndarray:
        """C(q, v) v (N m): the non-linear effects less gravity (those of the model without it,
        exactly, and one pass of the recursion where subtracting g(q) would take two)."""
        return pin.nonLinearEffects(self._no_gravity, self._no_gravity_data, q, v)

    def axis_terms(self, q):
        """The line's origin in the world (m), its axis in the world (a unit vector), the
        translational Jacobian of its origin (3 x n), and that of a point's move along the axis
        (3 x n, per m): from the origin and the point 1 m along, a point's Jacobian being
        linear in its place in the body."""
        model, data, world = self._model, self._data, pin.LOCAL_WORLD_ALIGNED
        pin.computeJointJacobians(model, data, q)
        origin = pin.updateFramePlacement(model, data, self._origin).translation.copy()
        along = pin.updateFramePlacement(model, data, self._along).translation
        J0 = pin.getFrameJacobian(model, data, self._origin, world)[:3]
        return origin, along - origin, J0, pin.getFrameJacobian(model, data, self._along, world)[:3] - J0
