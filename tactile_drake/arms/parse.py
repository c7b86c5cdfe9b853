"""Parsing an arm of the registry into a plant: its model file, its base welded to the world."""

import contextlib
import logging

from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arms import arm_description
from tactile_drake.base.paths import make_parser


def parse_model_file(plant: MultibodyPlant, description) -> object:
    """The arm's model file parsed into `plant` as it is (its packages resolved, nothing welded,
    added or renamed): the model instance. What `add_arm` builds on, and what a scenario's own
    arm is checked against."""
    packages = description.package_map() if description.package_map is not None else None
    with _quiet_about_unsupported_urdf_tags():
        (instance,) = make_parser(plant, packages).AddModels(url=description.model_url)
    return instance


def add_arm(plant: MultibodyPlant, name: str = "tsetserukou") -> object:
    """Parses the arm `name` into `plant` and welds its base to the world; its `welded_joints`
    become welds and, where its file declares none, its joints get actuators.

    Returns the model instance; call `elastic_arm` or `rigid_arm` (plant, instance) after
    `Finalize()`.
    """
    description = arm_description(name)
    instance = parse_model_file(plant, description)
    if description.welded_joints:
        # A welded joint's coupler (a URDF mimic) must go first: Drake removes a joint only
        # from a plant without user-added constraints.
        for constraint in plant.GetConstraintIds():
            plant.RemoveConstraint(constraint)
    for joint_name in description.welded_joints:
        joint = plant.GetJointByName(joint_name, instance)
        parent, child = joint.frame_on_parent(), joint.frame_on_child()
        plant.RemoveJoint(joint)
        plant.WeldFrames(parent, child, RigidTransform())  # the joint at zero: its frames coincide
    if description.joint_torque_limits_nm is not None:
        actuated = {plant.get_joint_actuator(a).joint().name() for a in plant.GetJointActuatorIndices(instance)}
        for joint_name, limit in zip(description.joint_names, description.joint_torque_limits_nm):
            if joint_name not in actuated:
                plant.AddJointActuator(f"{joint_name}_actuator", plant.GetJointByName(joint_name, instance), float(limit))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(description.base_frame, instance), RigidTransform())
    return instance


# URDF tags that Drake's parser ignores with a warning at every parse, and that mean nothing to a
# simulation (a real controller's safety limits).
IGNORED_URDF_TAGS = ("'safety_controller'",)


class _IgnoredTags(logging.Filter):
    def filter(self, record) -> bool:
        return not any(tag in record.getMessage() for tag in IGNORED_URDF_TAGS)


@contextlib.contextmanager
def _quiet_about_unsupported_urdf_tags():
    """Drake's warnings while parsing, less those about `IGNORED_URDF_TAGS`."""
    quiet = _IgnoredTags()
    logger = logging.getLogger("drake")
    logger.addFilter(quiet)
    try:
        yield
    finally:
        logger.removeFilter(quiet)


def exclude_self_collisions(plant: MultibodyPlant, scene_graph, instance) -> None:
    """Where the arm's description says `self_collisions: False`, no collision geometry of the arm
    `instance` may touch another of it; nothing otherwise."""
    description = arm_description(plant.GetModelInstanceName(instance))
    if description.self_collisions:
        return
    geometries = [g for index in plant.GetBodyIndices(instance) for g in plant.GetCollisionGeometriesForBody(plant.get_body(index))]
    scene_graph.collision_filter_manager().Apply(CollisionFilterDeclaration().ExcludeWithin(GeometrySet(geometries)))


def arm_model_plant(name: str):
    """A continuous MultibodyPlant holding only the arm `name`, finalized: a controller's or a
    score's own model of the arm. Returns (plant, model instance)."""
    plant = MultibodyPlant(0.0)
    instance = add_arm(plant, name)
    plant.Finalize()
    return plant, instance
