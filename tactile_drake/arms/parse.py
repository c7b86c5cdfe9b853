"""Parsing an arm of the registry into a plant: its model file, its base welded to the world."""

from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arms import arm_description
from tactile_drake.base.paths import make_parser


def add_arm(plant: MultibodyPlant, name: str = "tsetserukou") -> object:
    """Parses the arm `name` into `plant` and welds its base to the world.

    Returns the model instance; call `elastic_arm` or `rigid_arm` (plant, instance) after
    `Finalize()`.
    """
    description = arm_description(name)
    (instance,) = make_parser(plant).AddModels(url=description.model_url)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(description.base_frame, instance), RigidTransform())
    return instance


def arm_model_plant(name: str):
    """A continuous MultibodyPlant holding only the arm `name`, finalized: a controller's or a
    score's own model of the arm. Returns (plant, model instance)."""
    plant = MultibodyPlant(0.0)
    instance = add_arm(plant, name)
    plant.Finalize()
    return plant, instance
