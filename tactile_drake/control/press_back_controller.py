"""A sampled system that presses a holding arm back into a contact it has located, for its
stiffness to be measured (the phases: `control.press_back`)."""

import numpy as np

from tactile_drake.base.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.control.press_back import MEASURING, WAIT, PressBackParams, PressState, press_step, pressed_m
from tactile_drake.perception.contact_point_isolator import ISOLATION
from tactile_drake.perception.press_stiffness import PRESS, point_jacobian, press_direction_rad
from tactile_drake.perception.rigid_arm_dynamics import RigidArmDynamics

# The state block's layout: the phases' state (`PressState`) as numbers.
_STATE = ("phase", "since_s", "located", "link", "px", "py", "pz", "nx", "ny", "nz")


def _state_of(values) -> PressState:
    phase, since, located, link = values[:4]
    return PressState(int(phase), float(since), bool(located), int(link), tuple(values[4:7]), tuple(values[7:10]))


def _values_of(state: PressState) -> np.ndarray:
    return np.array([state.phase, state.since_s, float(state.located), state.link, *state.point_W, *state.normal_W], dtype=float)


class PressBackController(DiscreteBlocksSystem):
    """The set point of a joint impedance that holds `pose_rad` and, once a contact is located,
    presses it `press_m` along its normal and back (`control.press_back`): the normal as the
    torques give it, against the isolator's fitted force (the object's push on the arm; in the
    friction cone about the surface normal, and along it where the contact has no friction to
    use), and the joint motion the least-norm one that moves the located point along it
    (`press_direction_rad`), taken at the capture from the encoders' angles and the arm's model.
    A contact whose point the isolator leaves ambiguous is not pressed. It reads what the arm
    perceives: the encoders, the observer's flag and the isolator's estimate (its point, its
    force and whether it is ambiguous); never the plant.

    Its rate: the sensors' (1 kHz), as the hold it drives.

    Input ports:
        joint_angles_rad: the encoders.
        isolation: the isolator's estimate (ISOLATION).
        contact: the observer's flag.
    Output ports:
        setpoint_torque_nm: K (q_pose + s dq), the hold's set point term (N m): s the press (m)
            along the normal, dq the press direction (rad/m).
        press: laid out by `perception.press_stiffness.PRESS`.
    """

    def __init__(self, dynamics: RigidArmDynamics, pose_rad, stiffness_nm_per_rad, params: PressBackParams, period_s: float = 0.001):
        super().__init__()
        n = len(pose_rad)
        self._dynamics, self._params = dynamics, params
        self._pose, self._K = np.asarray(pose_rad, dtype=float), np.asarray(stiffness_nm_per_rad, dtype=float)
        self._q_port = self.DeclareVectorInputPort("joint_angles_rad", n)
        self._isolation_port = self.DeclareVectorInputPort("isolation", ISOLATION.size)
        self._contact_port = self.DeclareVectorInputPort("contact", 1)
        self._declare_blocks(
            {"state": len(_STATE), "direction": n, "setpoint": n, "press": PRESS.size},
            initial={"state": _values_of(PressState()), "setpoint": self._K * self._pose, "press": PRESS.pack(link=-1.0)},
            outputs={"setpoint_torque_nm": "setpoint", "press": "press"},
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def _update(self, context, discrete_state):
        t = context.get_time()
        blocks = self._read_blocks(context)
        state = _state_of(blocks["state"])
        isolation = self._isolation_port.Eval(context)
        link = int(isolation[ISOLATION["link"]])
        contact = self._contact_port.Eval(context)[0] > 0.0
        # The contact's normal as the torques give it: against the force the object puts on the arm.
        force = isolation[ISOLATION["force_W_n"]]
        size = np.linalg.norm(force)
        located = contact and link >= 0 and isolation[ISOLATION["ambiguous"]] == 0.0 and size > 0.0
        normal = -force / max(size, 1e-12)
        new = press_step(state, t, located, contact, link, isolation[ISOLATION["point_W_m"]], normal, self._params)
        direction = blocks["direction"]
        if new.phase != state.phase and state.phase == WAIT:  # captured: the press direction at the encoders' angles
            q = self._q_port.Eval(context)
            J = point_jacobian(self._dynamics.link_pose_and_jacobian(q, new.link), new.point_W)
            direction = press_direction_rad(J, new.normal_W)
        s = pressed_m(new, t, self._params)
        self._write_blocks(discrete_state, {
            "state": _values_of(new),
            "direction": direction,
            "setpoint": self._K * (self._pose + s * direction),
            "press": PRESS.pack(phase=float(new.phase), measuring=MEASURING.get(new.phase, 0.0), link=float(new.link), point_W_m=new.point_W, normal_W=new.normal_W, pressed_m=s),
        })
