"""The stage machine of tactile obstacle avoidance (seed 000 section IV, Figs. 8-9) as a system: the
ports and the state around `tactile_drake.control.contour_stages`, whose functions are the stages."""

import dataclasses

from tactile_drake.base.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.control.contour_params import ContourTrackerParams
from tactile_drake.control.contour_stages import tracker_tick
from tactile_drake.control.contour_state import FREE, TrackerReading, TrackerState
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.contact_estimation import ESTIMATE

# The TrackerState fields held as vectors (the others are scalars), each a state block of its name.
_VECTOR_FIELDS = ("desired_rad", "rate_rad_per_s", "stiffness_nm_per_rad", "push", "torque_integral_nm_s")
_SCALAR_FIELDS = tuple(field.name for field in dataclasses.fields(TrackerState) if field.name not in _VECTOR_FIELDS)


class ContourTracker(DiscreteBlocksSystem):
    """Reaches for a target, and when the arm meets an unknown obstacle, follows its outline at
    a constant contact force until the target is free (seed 000 section IV). The stages (free,
    back_off, probe, follow, reached, fault, blocked) and what each does are those of
    `tactile_drake.control.contour_stages`; this system reads its ports once a tick (`TrackerReading`,
    with the arm model at the link angles as callables that only a stage that needs them calls),
    runs one tick of the stage machine (`tracker_tick`) and holds its state (`TrackerState`, the
    stage, and the outputs) as named discrete blocks. It sees the observer's link angles, contact
    flag and external torques and the estimator's outputs only.

    Python: the stage machine's branches (and the arm model's Jacobians a stage asks for).

    Input ports:
        link_angles_rad: the observer's link angles.
        contact: the observer's contact flag.
        external_torque_nm: the observer's external torques.
        estimate: the contact estimator's ESTIMATE vector.
        contact_distance_m: the estimator's running contact distance from the elbow.
        push_direction: the estimator's running direction of the force on the arm.
        contact_force_n: the estimator's running force magnitude, newtons.
        fault: the fault monitor's flag (1: a sensor has failed).
    Output ports:
        desired_angles_rad: theta_d for the joint impedance.
        stiffness_nm_per_rad: K for the joint impedance.
        stage: the stage index (STAGE_NAMES).
        measure: 1 while probing (for the estimator).
        following: 1 while following the outline in contact (for the shape gatherer).
        indentation_m: how far the object's surface is pressed in at the present force, by the
            estimator's fitted contact law F = c delta^n (0 before the estimate).
        contact_force_n: the force magnitude the tracker holds, newtons.
        contact_distance_m: the contact's distance from the elbow that the following uses (the
            estimator's, or the last one where the torques cannot tell it); the forearm's length
            means its rounded tip. For the shape gatherer, so that both agree on the place.
        finished: 1 once the task is over: the target reached, a fault stop, or blocked and
            turned off the object (its flag down for `back_off_clear_s`).
        holding: 1 while following with the force loop holding |F| on the object (the target
            lies beyond it); 0 in the let-go, as the target's way leaves the object.

    While following, |F| is read from the elbow's torque at the estimator's torque-ratio contact
    distance: the shoulder's sensor carries the arm's weight, so its non-linearity shifts its
    reading by up to 0.1-0.2 Nm as the arm moves far from where it was tared.
    """

    def __init__(self, arm_model: ArmModel, start_angles_rad, params: ContourTrackerParams, period_s: float = 0.001):
        super().__init__()
        n = arm_model.arm.num_joints
        self._model = arm_model
        self._params = params
        self._period_s = period_s
        self._link_port = self.DeclareVectorInputPort("link_angles_rad", n)
        self._contact_port = self.DeclareVectorInputPort("contact", 1)
        self._external_port = self.DeclareVectorInputPort("external_torque_nm", n)
        self._estimate_port = self.DeclareVectorInputPort("estimate", ESTIMATE.size)
        self._distance_port = self.DeclareVectorInputPort("contact_distance_m", 1)
        self._push_port = self.DeclareVectorInputPort("push_direction", 3)
        self._force_port = self.DeclareVectorInputPort("contact_force_n", 1)
        self._fault_port = self.DeclareVectorInputPort("fault", 1)
        # TrackerState's fields, the stage, and the outputs that are not among them.
        sizes = {"desired_rad": n, "rate_rad_per_s": n, "stiffness_nm_per_rad": n, "push": 3, "torque_integral_nm_s": n}
        self._declare_blocks(
            {**sizes, **dict.fromkeys(_SCALAR_FIELDS, 1), "stage": 1, "measure": 1, "following": 1, "force_n": 1, "finished": 1},
            initial={"desired_rad": start_angles_rad, "stiffness_nm_per_rad": params.nominal_stiffness_nm_per_rad, "stage": FREE},
            outputs={
                "desired_angles_rad": "desired_rad",
                "stiffness_nm_per_rad": "stiffness_nm_per_rad",
                "stage": "stage",
                "measure": "measure",
                "following": "following",
                "indentation_m": "indentation_m",
                "contact_force_n": "force_n",
                "contact_distance_m": "distance_m",
                "finished": "finished",
                "holding": "holding",
            },
        )
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def _read(self, context) -> TrackerReading:
        """The ports, read once, and the arm model at the link angles read."""
        model, link = self._model, self._link_port.Eval(context)
        return TrackerReading(
            time_s=context.get_time(),
            link_rad=link,
            external_torque_nm=self._external_port.Eval(context),
            estimate=self._estimate_port.Eval(context),
            contact=bool(self._contact_port.Eval(context)[0]),
            force_n=float(self._force_port.Eval(context)[0]),
            push_direction=self._push_port.Eval(context),
            contact_distance_m=float(self._distance_port.Eval(context)[0]),
            fault=bool(self._fault_port.Eval(context)[0]),
            forearm_line_m=lambda: model.forearm_line_m(link),
            forearm_jacobian=lambda distance_m: model.forearm_point_jacobian(link, distance_m)[1],
        )

    def _update(self, context, discrete_state):
        if context.get_time() == 0.0:
            return  # the observers take their first sample now: hold until the next
        x = self._read_blocks(context)
        state = TrackerState(**{name: x[name] for name in _VECTOR_FIELDS}, **{name: float(x[name][0]) for name in _SCALAR_FIELDS})
        tick = tracker_tick(int(x["stage"][0]), state, self._read(context), self._params, self._period_s)
        x = {name: getattr(tick.state, name) for name in _VECTOR_FIELDS + _SCALAR_FIELDS}
        x.update(stage=float(tick.stage), measure=float(tick.measure), following=float(tick.following), force_n=tick.force_n, finished=float(tick.finished))
        self._write_blocks(discrete_state, x)
