"""A sampled system that measures the stiffness of an object that the arm presses
(`perception.press_stiffness.press_stiffness`), from the two levels its controller holds."""

import numpy as np

from tactile_drake.base.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.base.signal_layout import SignalLayout
from tactile_drake.perception.press_stiffness import PRESS, point_jacobian, press_stiffness
from tactile_drake.perception.rigid_arm_dynamics import RigidArmDynamics
from tactile_drake.perception.rigid_momentum_observer import THRESHOLD_SIGMAS

# The estimate: made (1 once the second level is measured), the link pressed, the object's
# stiffness from the encoders and whether it is a lower bound, seed 000's from the command
# (combined, k_r) and its bound, the point's motion and the force's increment between the levels.
PRESS_ESTIMATE = SignalLayout(
    "done", "link", "stiffness_n_per_m", "stiffness_lower_bound", "stiffness_combined_n_per_m", "stiffness_combined_lower_bound",
    "arm_stiffness_n_per_m", "total_stiffness_n_per_m", "delta_x_m", "delta_force_n", "time_s",
)


class PressStiffnessEstimator(DiscreteBlocksSystem):
    """Means the encoders' angles and the observer's contact torques over each level the press
    holds (its `measuring` 1, then 2), and once the second has ended, the object's stiffness at
    the pressed point along its normal (`press_stiffness`), the arm's model giving the point's
    Jacobian at the first level's mean angles. The estimate holds until the next press's. It
    reads the encoders, the observer and the controller's press; never the plant.

    Its rate: the sensors' (1 kHz), the means of every sample.

    Args:
        dynamics: the arm's model (its kinematics).
        stiffness_nm_per_rad: the joint impedance's stiffness (for seed 000's k_r).
        press_m: the set point's press between the levels, m.
        angle_resolution_rad: the encoders' resolution.

    Input ports:
        joint_angles_rad: the encoders.
        contact_torque_nm, contact_threshold_nm: the observer's contact torques and their
            thresholds (N m; each joint's noise is its threshold over THRESHOLD_SIGMAS).
        press: the controller's press (PRESS).
    Output ports:
        estimate: laid out by PRESS_ESTIMATE.
    """

    def __init__(self, dynamics: RigidArmDynamics, stiffness_nm_per_rad, press_m: float, angle_resolution_rad: float, period_s: float = 0.001):
        super().__init__()
        n = dynamics.num_joints
        self._dynamics, self._K, self._press_m = dynamics, np.asarray(stiffness_nm_per_rad, dtype=float), float(press_m)
        self._angle_sigma = angle_resolution_rad / np.sqrt(12.0)
        self._q_port = self.DeclareVectorInputPort("joint_angles_rad", n)
        self._torque_port = self.DeclareVectorInputPort("contact_torque_nm", n)
        self._threshold_port = self.DeclareVectorInputPort("contact_threshold_nm", n)
        self._press_port = self.DeclareVectorInputPort("press", PRESS.size)
        # Each level's sums: count, angles, torques, thresholds.
        self._declare_blocks(
            {"level_1": 1 + 3 * n, "level_2": 1 + 3 * n, "estimate": PRESS_ESTIMATE.size},
            initial={"estimate": PRESS_ESTIMATE.pack(link=-1.0)},
            outputs={"estimate": "estimate"},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def _update(self, context, discrete_state):
        press = self._press_port.Eval(context)
        measuring = int(press[PRESS["measuring"]])
        blocks = self._read_blocks(context)
        if measuring in (1, 2):
            sample = np.concatenate([[1.0], self._q_port.Eval(context), self._torque_port.Eval(context), self._threshold_port.Eval(context)])
            name = f"level_{measuring}"
            updates = {name: blocks[name] + sample}
            if blocks["estimate"][PRESS_ESTIMATE["done"]] > 0:  # a new press: the last estimate is over
                updates["estimate"] = blocks["estimate"]  # a copy (`_read_blocks`)
                updates["estimate"][PRESS_ESTIMATE["done"]] = 0.0
            self._write_blocks(discrete_state, updates)
        elif blocks["level_2"][0] > 0:  # the second level has ended: estimate, and start the sums afresh
            self._write_blocks(discrete_state, {"estimate": self._estimate(blocks, press, context.get_time()), "level_1": 0.0, "level_2": 0.0})

    def _estimate(self, blocks, press, t) -> np.ndarray:
        n = len(self._K)
        level_1, level_2 = blocks["level_1"], blocks["level_2"]
        mean_1, mean_2 = level_1[1:] / level_1[0], level_2[1:] / level_2[0]
        q_1, q_2 = mean_1[:n], mean_2[:n]
        link = int(press[PRESS["link"]])
        m = link + 1
        J = point_jacobian(self._dynamics.link_pose_and_jacobian(q_1, link), press[PRESS["point_W_m"]])[:, :m]
        sigma = mean_1[2 * n : 2 * n + m] / THRESHOLD_SIGMAS
        figures = press_stiffness(
            J, press[PRESS["normal_W"]], (q_2 - q_1)[:m], (mean_2[n : n + m] - mean_1[n : n + m]), self._press_m, sigma,
            np.full(m, self._angle_sigma), int(min(level_1[0], level_2[0])), self._K[:m],
        )
        return PRESS_ESTIMATE.pack(done=1.0, link=float(link), time_s=t, **{k: float(v) for k, v in figures.items()})
