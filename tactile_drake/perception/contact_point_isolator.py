"""A sampled system that locates a single contact on the touched link and its force, from the
momentum observer's external torques (`perception.contact_point_isolation.isolate`)."""

import numpy as np

from tactile_drake.base.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.base.signal_layout import SignalLayout
from tactile_drake.perception.contact_point_isolation import isolate
from tactile_drake.perception.rigid_arm_dynamics import RigidArmDynamics
from tactile_drake.perception.rigid_momentum_observer import THRESHOLD_SIGMAS

# The estimate: its point and force (world frame), whether it is ambiguous and the candidate
# set's spread, the link it is on (-1: no estimate), its weighted residual, the link's outward
# normal at the point (world frame).
ISOLATION = SignalLayout(("point_W_m", 3), ("force_W_n", 3), "ambiguous", "spread_m", "link", "residual", ("normal_W", 3))


def point_jacobians_T(dynamics: RigidArmDynamics, q_rad, link: int, points_L, normals_L):
    """The candidates in the world: (points (N, 3), normals (N, 3), J_p^T (N, link + 1, 3)) on the
    joints up to `link`, with J_p = J_v - [p - o]x J_w of the link's frame origin o."""
    R, o, J = dynamics.link_pose_and_jacobian(q_rad, link)
    points = points_L @ R.T + o
    normals = normals_L @ R.T
    J_w, J_v = J[:3, : link + 1], J[3:, : link + 1]
    r = points - o
    # [r]x J_w for every point: the cross product of r with each column of J_w.
    cross = np.stack([r[:, 1, None] * J_w[2] - r[:, 2, None] * J_w[1], r[:, 2, None] * J_w[0] - r[:, 0, None] * J_w[2], r[:, 0, None] * J_w[1] - r[:, 1, None] * J_w[0]], axis=1)
    J_p = J_v[None] - cross
    return points, normals, np.transpose(J_p, (0, 2, 1))


# The refinement's neighbourhood: fine samples within this many coarse spacings of the best point.
REFINE_RADIUS_SPACINGS = 1.5


def refine_point(dynamics: RigidArmDynamics, q_rad, link: int, fine_points_L, fine_normals_L, best_W, torque, weights, mu: float, radius_m: float):
    """The search again on the link's fine samples within `radius_m` of the coarse search's best
    point `best_W` (world): its (point, normal, force, residual) in the world, or None where no
    fine sample lies that near. The coarse search's 1 cm spacing leaves a point up to half of it
    off; a fine surface searched whole would cost its samples' ratio squared."""
    R, o, _ = dynamics.link_pose_and_jacobian(q_rad, link)
    best_L = R.T @ (np.asarray(best_W, dtype=float) - o)
    near = np.linalg.norm(fine_points_L - best_L, axis=1) <= radius_m
    if not near.any():
        return None
    points, normals, jacobians_T = point_jacobians_T(dynamics, q_rad, link, fine_points_L[near], fine_normals_L[near])
    found = isolate(points, normals, jacobians_T, torque, weights, mu)
    return found.point_W, found.normal_W, found.force_W, found.residual


class ContactPointIsolator(DiscreteBlocksSystem):
    """Every `period_s`, while the observer flags a contact: the point on the named link's
    surface and the force that best explain its external torques on the joints up to that link,
    weighted by each joint's noise (its threshold over THRESHOLD_SIGMAS), with the ambiguity of
    the answer. It reads the encoders' angles and the observer's outputs, and the arm's own model
    and surface; never the plant.

    Its rate: 20 Hz by default. One search costs tens of milliseconds (a fit in the friction cone
    at each of the link's surface points), and a single contact's place changes slowly against
    the observer's 40 ms lag; the flag, the torques and the link stay the observer's, at 1 kHz.

    Args:
        dynamics: the arm's model (its kinematics).
        surfaces: link index -> (points, outward normals) in its frame (`link_surface.link_surfaces`).
        mu: the friction coefficient the cone allows.
        fine_surfaces: the same, sampled finer (None: no refinement). Where the answer is one
            point (not ambiguous), it is refined on them (`refine_point`) within
            REFINE_RADIUS_SPACINGS of the coarse spacing `spacing_m`.

    Input ports:
        joint_angles_rad: the encoders.
        contact_torque_nm, contact_threshold_nm: the observer's contact torques and their
            thresholds (N m: the residual from its tare, where the arm rests).
        touched_link, contact: the observer's link (-1: none) and flag.
    Output ports:
        isolation: laid out by ISOLATION.
    """

    def __init__(self, dynamics: RigidArmDynamics, surfaces: dict, mu: float = 0.5, period_s: float = 0.05, fine_surfaces: dict | None = None, spacing_m: float = 0.01):
        super().__init__()
        n = dynamics.num_joints
        self._dynamics, self._surfaces, self._mu = dynamics, surfaces, mu
        self._fine_surfaces, self._refine_radius_m = fine_surfaces, REFINE_RADIUS_SPACINGS * spacing_m
        self._q_port = self.DeclareVectorInputPort("joint_angles_rad", n)
        self._torque_port = self.DeclareVectorInputPort("contact_torque_nm", n)
        self._threshold_port = self.DeclareVectorInputPort("contact_threshold_nm", n)
        self._link_port = self.DeclareVectorInputPort("touched_link", 1)
        self._contact_port = self.DeclareVectorInputPort("contact", 1)
        self._declare_blocks({"isolation": ISOLATION.size}, initial={"isolation": ISOLATION.pack(link=-1.0)}, outputs={"isolation": "isolation"})
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def _update(self, context, discrete_state):
        link = int(self._link_port.Eval(context)[0])
        if self._contact_port.Eval(context)[0] == 0.0 or link < 0 or link not in self._surfaces:
            self._write_blocks(discrete_state, {"isolation": ISOLATION.pack(link=-1.0)})
            return
        q = self._q_port.Eval(context)
        points, normals, jacobians_T = point_jacobians_T(self._dynamics, q, link, *self._surfaces[link])
        weights = self._threshold_port.Eval(context)[: link + 1] / THRESHOLD_SIGMAS
        torque = self._torque_port.Eval(context)[: link + 1]
        found = isolate(points, normals, jacobians_T, torque, weights, self._mu)
        point, normal, force, residual = found.point_W, found.normal_W, found.force_W, found.residual
        if self._fine_surfaces is not None and not found.ambiguous and link in self._fine_surfaces:
            refined = refine_point(self._dynamics, q, link, *self._fine_surfaces[link], point, torque, weights, self._mu, self._refine_radius_m)
            if refined is not None and refined[3] <= residual:
                point, normal, force, residual = refined
        self._write_blocks(discrete_state, {"isolation": ISOLATION.pack(
            point_W_m=point, force_W_n=force, ambiguous=float(found.ambiguous), spread_m=found.spread_m, link=float(link), residual=residual, normal_W=normal,
        )})
