"""A sampled system that locates a single contact on the touched link and its force, from the
momentum observer's external torques (`perception.contact_point_isolation.isolate`)."""

import numpy as np

from tactile_drake.base.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.base.signal_layout import SignalLayout
from tactile_drake.perception.contact_point_isolation import isolate
from tactile_drake.perception.rigid_arm_dynamics import RigidArmDynamics
from tactile_drake.perception.rigid_momentum_observer import THRESHOLD_SIGMAS

# The estimate: its point and force (world frame), whether it is ambiguous and the candidate
# set's spread, the link it is on (-1: no estimate), its weighted residual.
ISOLATION = SignalLayout(("point_W_m", 3), ("force_W_n", 3), "ambiguous", "spread_m", "link", "residual")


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

    Input ports:
        joint_angles_rad: the encoders.
        external_torque_nm, threshold_nm: the observer's residual and thresholds (N m).
        touched_link, contact: the observer's link (-1: none) and flag.
    Output ports:
        isolation: laid out by ISOLATION.
    """

    def __init__(self, dynamics: RigidArmDynamics, surfaces: dict, mu: float = 0.5, period_s: float = 0.05):
        super().__init__()
        n = dynamics.num_joints
        self._dynamics, self._surfaces, self._mu = dynamics, surfaces, mu
        self._q_port = self.DeclareVectorInputPort("joint_angles_rad", n)
        self._torque_port = self.DeclareVectorInputPort("external_torque_nm", n)
        self._threshold_port = self.DeclareVectorInputPort("threshold_nm", n)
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
        found = isolate(points, normals, jacobians_T, self._torque_port.Eval(context)[: link + 1], weights, self._mu)
        self._write_blocks(discrete_state, {"isolation": ISOLATION.pack(
            point_W_m=found.point_W, force_W_n=found.force_W, ambiguous=float(found.ambiguous), spread_m=found.spread_m, link=float(link), residual=found.residual,
        )})
