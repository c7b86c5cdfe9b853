"""A built station's start and target, checked before it runs: no object of the scenario may
overlap the arm at the start (a scenario mistake that would otherwise start with a violent push),
nor at the target pose where the task has one (a target inside an object cannot be reached
without pressing through it: no run can succeed, so none is started)."""

from tactile_drake.core.scenario import ScenarioError

# Overlaps shallower than this count as touching (a run may start in light contact).
TOUCH_TOLERANCE_M = 1e-4


def overlaps_at_start(station) -> list:
    """(object index, arm body name, depth in m) for every object that penetrates the arm in the
    station's default state, deepest first."""
    return overlaps_at_pose(station, None)


def overlaps_at_pose(station, link_angles_rad) -> list:
    """(object index, arm body name, depth in m) for every object that penetrates the arm with
    its links at `link_angles_rad` (the station's default state where None), deepest first."""
    plant = station.plant
    context = plant.GetMyContextFromRoot(station.diagram.CreateDefaultContext())
    if link_angles_rad is not None:
        arm = station.arm
        for name, angle in zip(arm.params.joint_names, link_angles_rad):
            plant.GetJointByName(name, arm.model_instance).set_angle(context, float(angle))
    query = plant.get_geometry_query_input_port().Eval(context)
    inspector = query.inspector()
    index_of = {obj.geometry_id: i for i, obj in enumerate(station.objects)}
    arm_bodies = set(plant.GetBodyIndices(station.arm.model_instance))
    found = []
    for pair in query.ComputePointPairPenetration():
        for ours, other in ((pair.id_A, pair.id_B), (pair.id_B, pair.id_A)):
            body = plant.GetBodyFromFrameId(inspector.GetFrameId(other))
            if ours in index_of and body.index() in arm_bodies and pair.depth > TOUCH_TOLERANCE_M:
                found.append((index_of[ours], body.name(), float(pair.depth)))
    return sorted(found, key=lambda item: -item[2])


def check_start_clear(station) -> None:
    """ScenarioError naming the object, the arm's link and the depth, if any object overlaps the
    arm at the start."""
    overlaps = overlaps_at_start(station)
    if overlaps:
        index, body, depth = overlaps[0]
        name = station.objects[index].spec.name
        raise ScenarioError(
            f"objects[{index}].position_m: {name!r} overlaps the arm's {body} by {1000 * depth:.1f} mm at the start; move it clear of the start pose"
        )


def check_target_clear(station) -> None:
    """ScenarioError naming the object, the arm's link and the depth, if any object overlaps the
    arm at the task's target pose (`station.target_link_angles_rad`; no check where None)."""
    target = station.target_link_angles_rad
    if target is None:
        return
    overlaps = overlaps_at_pose(station, target)
    if overlaps:
        index, body, depth = overlaps[0]
        name = station.objects[index].spec.name
        raise ScenarioError(
            f"objects[{index}].position_m: {name!r} overlaps the arm's {body} by {1000 * depth:.1f} mm at the target pose; no path can reach it, move the object or the target"
        )
