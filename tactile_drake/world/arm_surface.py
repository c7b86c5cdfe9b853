"""An arm's collision geometry as rigid hydroelastic surfaces, for an arm whose model file gives
its geometry no contact properties of its own (a model nobody here wrote): the compliant objects
then meet it through hydroelastic contact, as the library's own arms."""

from pydrake.geometry import AddContactMaterial, AddRigidHydroelasticProperties, ProximityProperties, RoleAssign
from pydrake.multibody.plant import CoulombFriction

# The arm's surfaces: a 5 mm mesh of its primitives, a moderate friction (painted aluminium on
# rubber), no dissipation of their own (the objects' material sets the contact's).
ARM_MESH_RESOLUTION_M = 0.005
ARM_FRICTION = 0.5


def make_arm_rigid_hydroelastic(plant, scene_graph, instance, resolution_hint_m: float = ARM_MESH_RESOLUTION_M, friction: float = ARM_FRICTION) -> int:
    """Replaces the proximity properties of every collision geometry of the arm `instance` by rigid
    hydroelastic ones (before Finalize). Returns how many geometries it changed."""
    count = 0
    for index in plant.GetBodyIndices(instance):
        for geometry in plant.GetCollisionGeometriesForBody(plant.get_body(index)):
            props = ProximityProperties()
            AddRigidHydroelasticProperties(resolution_hint_m, props)
            AddContactMaterial(None, None, CoulombFriction(friction, friction), props)
            props.AddProperty("material", "relaxation_time", 0.0)
            scene_graph.AssignRole(plant.get_source_id(), geometry, props, RoleAssign.kReplace)
            count += 1
    return count
