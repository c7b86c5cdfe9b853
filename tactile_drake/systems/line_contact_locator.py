"""Contact points from the intersection of successive forearm lines (seed 000 section III-C)."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from tactile_drake.arm_model import ArmModel
from tactile_drake.contact_localization import line_intersection

# The forearm must turn at least this much between two lines for their intersection to be
# well conditioned (the position error scales as the line noise over this angle).
MIN_TURN_RAD = np.radians(0.5)
# Intersections nearer the elbow than this are the joint itself, not a contact.
MIN_DISTANCE_FROM_JOINT_M = 0.02
# At most this many points are kept.
CAPACITY = 2000


def surface_point_from_lines(elbow_a, axis_a, elbow_b, axis_b, push_direction, radius_m, length_m, max_gap_m=0.005):
    """Seed 000 III-C: while the forearm moves along an object, its successive axis lines meet at
    the contact (the forearm rolls around it). The point where two axis lines meet, moved by the
    forearm's radius against the push the arm feels (the object is on that side), is the contact
    on the surface. None for lines that do not meet (skew by more than `max_gap_m`) or meet off
    the forearm."""
    met = line_intersection(elbow_a, axis_a, elbow_b, axis_b)
    if met is None or met[1] > max_gap_m:
        return None
    point, _ = met
    # Lines that turn about the elbow (the forearm swinging free or pressing, not moving along
    # an object) meet at the joint: that is no contact.
    if not MIN_DISTANCE_FROM_JOINT_M <= (point - elbow_b) @ axis_b <= length_m:
        return None
    push = np.asarray(push_direction, dtype=float)
    push = push - (push @ axis_b) * axis_b
    if np.linalg.norm(push) < 1e-9:
        return None
    return point - radius_m * push / np.linalg.norm(push)


class LineContactLocator(LeafSystem):
    """Collects contact points while the arm moves along an object: every time the
    forearm has turned by MIN_TURN_RAD since the last stored line, the two lines' intersection
    gives a point (`surface_point_from_lines`). The lines come from the model's kinematics at
    the observer's link angles (seed 000 eqs. 7-8). Sees encoder-derived angles only.

    Input ports:
        link_angles_rad: the observer's link-angle estimate.
        contact: 1 while the arm moves along an object in contact (the controller's slide phase
            with the observer's contact flag); lines are collected only then.
        push_direction: the direction of the contact force on the arm (the contact estimator's).
    Output ports:
        points: [count, t1, x1, y1, z1, t2, ...]: the points found so far (s, m, world frame).
    """

    def __init__(self, arm_model: ArmModel, period_s: float = 0.001):
        super().__init__()
        n = arm_model.arm.num_joints
        self._model = arm_model
        self._radius = arm_model.arm.params.forearm_radius_m
        self._link_port = self.DeclareVectorInputPort("link_angles_rad", n)
        self._contact_port = self.DeclareVectorInputPort("contact", 1)
        self._push_port = self.DeclareVectorInputPort("push_direction", 3)
        self._length = arm_model.arm.params.forearm_length_m
        self.DeclareAbstractState(AbstractValue.Make({"line": None, "points": np.zeros((CAPACITY, 4)), "count": 0}))
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort("points", 1 + 4 * CAPACITY, self._calc_points, {self.all_state_ticket()})

    def _update(self, context, state):
        memory = dict(context.get_abstract_state(0).get_value())
        if not self._contact_port.Eval(context)[0]:
            if memory["line"] is not None:
                memory["line"] = None
                state.get_mutable_abstract_state(0).set_value(memory)
            return
        elbow, tip = self._model.forearm_line_m(self._link_port.Eval(context))
        axis = (tip - elbow) / np.linalg.norm(tip - elbow)
        if memory["line"] is None:
            memory["line"] = (elbow, axis)
        else:
            elbow_a, axis_a = memory["line"]
            if np.arccos(np.clip(axis_a @ axis, -1.0, 1.0)) >= MIN_TURN_RAD:
                point = surface_point_from_lines(
                    elbow_a, axis_a, elbow, axis, self._push_port.Eval(context), self._radius, self._length
                )
                if point is not None and memory["count"] < CAPACITY:
                    points = memory["points"].copy()
                    points[memory["count"]] = (context.get_time(), *point)
                    memory.update(points=points, count=memory["count"] + 1)
                memory["line"] = (elbow, axis)
        state.get_mutable_abstract_state(0).set_value(memory)

    def _calc_points(self, context, output):
        memory = context.get_abstract_state(0).get_value()
        output.SetFromVector(np.concatenate([[memory["count"]], memory["points"].ravel()]))
