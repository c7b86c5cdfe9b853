"""Contact points from the intersection of successive forearm lines (seed 000 section III-C), or
from the rounded tip's centre where the contact is on the tip; and the forearm's lines at the
first touch and at the release after sliding, where it lies on the barely pressed object."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from tactile_drake.base.abstract_state import AppendOnlyRows, ReplacedEntries
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.line_contact_location import (
    PAIR_TURN_RAD,
    POINT,
    TOUCH_LINE,
    WINDOW_TURN_RAD,
    surface_line,
    surface_point_from_window,
    tip_surface_point,
    turn_rad,
)

# A point every this much of the forearm's turn.
MIN_TURN_RAD = np.radians(0.5)
# Lines kept to meet (the last is the latest stored).
LINE_HISTORY = 32
# At most this many points are kept.
CAPACITY = 2000
# On the tip, a point is kept each time the tip has moved this far along the surface.
TIP_SPACING_M = 0.001


class LineContactLocator(LeafSystem):
    """Collects contact points while the arm moves along an object: every time the forearm has
    turned by `min_turn_rad` (MIN_TURN_RAD unless given) since the last stored line, the stored
    `surface_line`s within `window_turn_rad` (WINDOW_TURN_RAD) of the new one, once they span
    `pair_turn_rad` (PAIR_TURN_RAD), meet at a point (`surface_point_from_window`). The lines come from
    the model's kinematics at the observer's link angles (seed 000 eqs. 7-8). Sees
    encoder-derived angles only. It samples every `period_s`, the scenario's perception rate
    (`perception_rate_hz`).

    Python: it keeps a buffer of lines and intersects pairs of them.

    Input ports:
        link_angles_rad: the observer's link-angle estimate.
        contact: 1 while the arm moves along an object in contact (the controller's slide phase
            with the observer's contact flag); lines are collected only then, and kept between
            such spells while `contact_force_n` stays positive (cleared where it is unconnected).
        push_direction: the direction of the contact force on the arm (the contact estimator's).
        indentation_m (optional, unconnected means 0): how far the surface is pressed in.
        contact_distance_m (optional, unconnected means on the side): the contact's distance
            from the elbow (the contour tracker's); the forearm's length means on the rounded
            tip, where the point is `tip_surface_point` (kept every TIP_SPACING_M) instead of
            a lines' meeting.
        contact_force_n (optional, unconnected means no touch lines): the contact estimator's
            force, N (0 without contact).
    Output ports:
        points: [count, t1, x1, y1, z1, t2, ...]: the points found so far (s, m, world frame).
        touch_lines: two TOUCH_LINEs, the forearm's axis and the force (a) at the first tick
            of the first contact, (b) at the last tick of the first contact during which the
            arm slid (its release), with the first touch's force. At both the object is pressed
            in by the flag's small force only, so that the two lines, moved onto the surface,
            meet where the forearm pivoted over a vertex (`shape.meeting_of_touch_lines`).
            Zeros until found.
    """

    def __init__(self, arm_model: ArmModel, period_s: float = 0.001, min_turn_rad: float = MIN_TURN_RAD, pair_turn_rad: float = PAIR_TURN_RAD, window_turn_rad: float = WINDOW_TURN_RAD):
        super().__init__()
        self._min_turn_rad = min_turn_rad
        self._pair_turn_rad = max(pair_turn_rad, min_turn_rad)
        self._window_turn_rad = max(window_turn_rad, self._pair_turn_rad)
        n = arm_model.arm.num_joints
        self._model = arm_model
        self._radius = arm_model.arm.params.forearm_radius_m
        self._link_port = self.DeclareVectorInputPort("link_angles_rad", n)
        self._contact_port = self.DeclareVectorInputPort("contact", 1)
        self._push_port = self.DeclareVectorInputPort("push_direction", 3)
        self._indentation_port = self.DeclareVectorInputPort("indentation_m", 1)
        self._distance_port = self.DeclareVectorInputPort("contact_distance_m", 1)
        self._length = arm_model.arm.params.forearm_length_m
        self._force_port = self.DeclareVectorInputPort("contact_force_n", 1)
        empty_touch = np.zeros(TOUCH_LINE.size)
        self.DeclareAbstractState(
            AbstractValue.Make(
                ReplacedEntries(lines=[], points=AppendOnlyRows(CAPACITY, POINT.size), first_touch=empty_touch, release=empty_touch, touching=empty_touch, slid=False)
            )
        )
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_s, 0.0, self._update)
        self.DeclareVectorOutputPort("points", 1 + POINT.size * CAPACITY, self._calc_points, {self.all_state_ticket()})
        self.DeclareVectorOutputPort("touch_lines", 2 * TOUCH_LINE.size, self._calc_touch_lines, {self.all_state_ticket()})

    def _update(self, context, state):
        memory = ReplacedEntries(context.get_abstract_state(0).get_value())
        sliding = bool(self._contact_port.Eval(context)[0])
        force = self._force_port.Eval(context)[0] if self._force_port.HasValue(context) else 0.0
        if not sliding and force <= 0.0 and not memory["lines"] and not memory["touching"][0]:
            return  # free, and nothing to close
        elbow, tip = self._model.forearm_line_m(self._link_port.Eval(context))
        axis = (tip - elbow) / np.linalg.norm(tip - elbow)
        _track_touch(memory, np.concatenate([[1.0, context.get_time()], elbow, axis, [force]]), sliding)
        if not sliding:
            # Lines are added only while sliding at a steady force, but kept while the contact
            # lasts (its force, where the port is connected): a soft object's force dips out of
            # the steady band and back as the arm moves along it, and lines of two steady spells
            # are as good a pair as any (the window takes those within its turn only).
            if force <= 0.0 or not self._force_port.HasValue(context):
                memory["lines"] = []
            state.get_mutable_abstract_state(0).set_value(memory)
            return
        push = self._push_port.Eval(context)
        indentation = self._indentation_port.Eval(context)[0] if self._indentation_port.HasValue(context) else 0.0
        if self._distance_port.HasValue(context) and self._distance_port.Eval(context)[0] >= self._length:
            self._add_tip_point(context, memory, tip, push, indentation)
            state.get_mutable_abstract_state(0).set_value(memory)
            return
        line = surface_line(elbow, axis, push, self._radius, indentation)
        if line is None:
            state.get_mutable_abstract_state(0).set_value(memory)
            return
        if not memory["lines"]:
            memory["lines"] = [line]
        elif turn_rad(memory["lines"][-1][1], axis) >= self._min_turn_rad:
            memory["lines"] = (memory["lines"] + [line])[-LINE_HISTORY:]
            point = surface_point_from_window(memory["lines"], self._length, self._pair_turn_rad, self._window_turn_rad)
            if point is not None and not memory["points"].full:
                memory["points"] = memory["points"].append((context.get_time(), *point))
        state.get_mutable_abstract_state(0).set_value(memory)

    def _add_tip_point(self, context, memory, tip, push, indentation):
        """On the tip: its surface point, if it has moved on from the last one (`memory` updated)."""
        memory["lines"] = []  # a line from the tip's time would not meet the next one at a contact
        points = memory["points"]
        if np.linalg.norm(push) < 1e-9 or points.full:
            return
        point = tip_surface_point(tip, push, self._radius, indentation)
        if len(points) and np.linalg.norm(point - points.rows()[-1, POINT["position_m"]]) < TIP_SPACING_M:
            return
        memory["points"] = points.append((context.get_time(), *point))

    def _calc_points(self, context, output):
        memory = context.get_abstract_state(0).get_value()
        points = memory["points"]
        packed = np.zeros(1 + POINT.size * CAPACITY)
        packed[0] = len(points)
        packed[1 : 1 + POINT.size * len(points)] = points.rows().ravel()
        output.SetFromVector(packed)

    def _calc_touch_lines(self, context, output):
        memory = context.get_abstract_state(0).get_value()
        output.SetFromVector(np.concatenate([memory["first_touch"], memory["release"]]))


def _track_touch(memory: dict, line, sliding: bool):
    """One tick of the touch lines (`memory` updated): `line` a TOUCH_LINE of this tick, a touch
    while its force is positive. The first touch is the first such line; the release is the last
    line of the first touch during which the arm slid, with the first touch's force: both are
    where the contact flag changes, at its level. (As the torques fall toward the sensors' noise,
    the contact estimator's force is not to be trusted: 10-15 N over the last 25 ms, at 0.08 N
    true, on sponge. Nor is its push at the first touch: from torques just over the flag's level
    its direction is unreliable, even its side; neither push is kept.)"""
    if line[TOUCH_LINE["force_n"]] > 0.0:
        if not memory["first_touch"][0]:
            memory["first_touch"] = line
        memory["touching"] = line
        memory["slid"] = memory["slid"] or sliding
    elif memory["touching"][0]:
        if memory["slid"] and not memory["release"][0]:
            release = memory["touching"].copy()
            release[TOUCH_LINE["force_n"]] = memory["first_touch"][TOUCH_LINE["force_n"]]
            memory["release"] = release
        memory.update(touching=np.zeros(TOUCH_LINE.size), slid=False)

