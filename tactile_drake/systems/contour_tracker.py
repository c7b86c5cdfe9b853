"""The stage machine of tactile obstacle avoidance (seed 000 section IV, Figs. 8-9)."""

import dataclasses

import numpy as np

from tactile_drake.arm_model import ArmModel
from tactile_drake.contour_following import (
    contact_normal_in_joint_space,
    force_from_joint_torque_n,
    force_correction_rate,
    low_pass_direction,
    on_upper_arm,
    press_sign,
    series_contact_stiffness_n_per_m,
    tangential_rate,
    toward_target_rate,
)
from tactile_drake.systems.contact_estimator import ESTIMATE, ESTIMATE_FIELDS, indentation_from_estimate_m
from tactile_drake.systems.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.systems.joint_impedance_controller import stiffness_for_class
from tactile_drake.vector3 import cross

# The stages, in the order a run passes them (blocked: the upper arm met the object).
FREE, BACK_OFF, PROBE, FOLLOW, REACHED, FAULT, BLOCKED = range(7)
STAGE_NAMES = ("free", "back_off", "probe", "follow", "reached", "fault", "blocked")


@dataclasses.dataclass(frozen=True)
class ContourTrackerParams:
    """How the tracker moves (all angles in radians)."""

    target_rad: np.ndarray  # link angles to reach, per joint
    moving_joints: np.ndarray  # 1 for the joints that move (others hold their start), per joint
    speed_rad_per_s: float  # joint-space speed of the following and of the free motion after it
    approach_speed_rad_per_s: float  # joint-space speed of the free motion until the first contact
    force_setpoint_n: float  # |F| held while following the outline
    nominal_stiffness_nm_per_rad: np.ndarray  # joint impedance before and against safe objects
    start_s: float = 0.1  # hold still this long first (the observers tare)
    start_ramp_s: float = 0.5  # then ease the free motion's speed in over this long
    probe_speed_rad_per_s: float = np.radians(3.0)  # the stiffness probe's elbow speed (seed Fig. 3)
    probe_joint: int = 3  # the joint that probes (the elbow)
    # The impedance while probing: stiff, so that the arm's compliance is its springs' and motor
    # loops' (the estimator's k_r model), Nm/rad.
    probe_stiffness_nm_per_rad: float = 5000.0
    # The desired angles' rate follows each stage's rate through a first-order lag of this time
    # constant: an elastic-joint arm rings on its springs after a step in velocity.
    rate_time_constant_s: float = 0.1
    back_off_clear_s: float = 0.3  # after the first contact, back off this long past its release
    release_s: float = 0.1  # the contact lost this long ends the following
    # While following, the contact is lost where |F| falls below this fraction of the set value:
    # after a large motion the sensors' non-linearity leaves offsets of a few hundredths of a
    # newton-metre that can hold the observer's flag up in free space.
    release_force_fraction: float = 0.2
    force_time_constant_s: float = 0.3  # of the force loop, against the estimated stiffness
    max_correction_rate_rad_per_s: float = 0.2
    # Where the forearm stands within this of square to the upper arm (|cos| of their angle),
    # tau_1 / tau_4 hardly depends on the contact's place: the last distance found is kept.
    min_localization_cos: float = 0.4
    stiffness_blend_s: float = 0.5  # after the probe, the stiffness moves to the class's over this long
    # After following this long the direction of travel along the outline is kept (a bug
    # algorithm's heading): where the target lies straight through the object, the arm goes on.
    heading_after_s: float = 0.5
    # The contact's direction, read from the torques, goes through a first-order lag of this
    # time constant: the torques carry the arm's own inertial torques too, and fed straight into
    # the directions of motion and of the force loop they close a loop that rings at 4-7 Hz
    # against a stiff surface under a sliding tip. An outline turns the direction far slower.
    normal_time_constant_s: float = 0.1
    # Contact points are gathered while |F| is within this fraction of the set value (a point
    # from two lines at different indentations is off along the line).
    steady_force_fraction: float = 0.2
    # A contact flag held without a break for this long while backing off with the elbow, the
    # elbow's external torque under this share of the upper arm's joints' (both integrated over
    # that time), is on the upper arm: backing off relieves a forearm contact, and its flag
    # drops or flickers as the force fades (a forearm contact on sponge in the reach into a box,
    # flickering, had its elbow's integral cancel out).
    upper_arm_confirm_s: float = 0.3
    upper_arm_torque_ratio: float = 0.05
    safety_torque_nm: float = 2.5  # a larger external torque at any joint stops the arm (fault) ...
    safety_time_s: float = 0.02  # ... when it lasts this long (an impact's spike does not)
    # In the fault stage (the safety limit, or the fault monitor's flag) the arm holds where it is
    # with this share of the nominal joint stiffness: it gives way, and pushes nothing further.
    fault_stiffness_ratio: float = 0.1
    target_tolerance_rad: float = 0.01  # desired and measured angles this near the target: reached


def task_finished(stage: int, since_s: float, time_s: float, clear_s: float) -> bool:
    """Whether the avoidance is over: reached, fault-stopped, or blocked with the flag down for
    `clear_s` (since `since_s`, -1 while it is up), the upper arm turned off the object."""
    return stage in (REACHED, FAULT) or (stage == BLOCKED and since_s >= 0 and time_s - since_s >= clear_s)


@dataclasses.dataclass
class _Tick:
    """What one update of the tracker read (once) and what its stage's step decided."""

    t: float
    link: np.ndarray  # the observer's link angles, rad
    external: np.ndarray  # the observer's external torques, Nm
    estimate: np.ndarray  # the estimator's ESTIMATE vector
    contact: bool  # the observer's flag
    known: bool  # the object's stiffness is measured
    touching: bool  # the flag, with |F| over the release fraction of the set value
    stage: int
    since: float  # the stage's timer (its meaning is the stage's)
    stiffness: np.ndarray  # the joint impedance's K, Nm/rad
    force: float  # |F|, N: the estimator's, or the following's own reading
    wanted: np.ndarray  # this stage's rate of the desired angles, rad/s (through the lag)
    correction: np.ndarray  # the force loop's rate, rad/s (outside the lag)


class ContourTracker(DiscreteBlocksSystem):
    """Reaches for a target, and when the arm meets an unknown obstacle, follows its outline at
    a constant contact force until the target is free (seed 000 section IV). Stages:

    free      the desired angles move toward the target at constant joint-space speed (slower
              until the first contact: the impact's force grows with the speed);
    back_off  on the first contact (the observer's flag) the elbow turns back, the way that all
              joints' torques say (`press_sign`), until the flag has been down for
              `back_off_clear_s`;
    probe     the elbow alone turns back into the object at the probe speed, the impedance stiff,
              while the contact estimator measures the object's stiffness (seed eqs. 2-6);
    follow    with the joint stiffness set from the object's class (softer against dangerous
              ones), the desired angles move along the outline: the target's rate with its part
              into the object removed, plus a force loop (proportional and integral) along the
              contact's joint-space normal that holds |F| at the set value
              (tactile_drake.contour_following). The contact may be on the forearm's side or
              on its rounded tip, as the estimator tells; its direction goes through a short
              lag (`normal_time_constant_s`). After `heading_after_s` the direction of travel
              along the outline is kept (a bug algorithm's heading), so that where the target
              lies straight through the object the arm goes on round it rather than dithering.
              Once the target's rate leaves the object the force loop lets go, and when |F| has
              stayed under `release_force_fraction` of the set value for `release_s` the arm
              is free;
    reached   the target is reached: hold;
    fault     an external torque stayed over the safety limit, or the fault monitor saw a sensor
              fail (its flag): hold the link angles of that moment, the stiffness
              `fault_stiffness_ratio` times the nominal, and move no further (the joint
              impedance, given the monitor's flag too, then holds its motors softly without the
              torques);
    blocked   the first contact was on the upper arm (`on_upper_arm`: its flag stays up through
              `upper_arm_confirm_s` of backing off, and the elbow feels none of it): the upper
              arm's joints turn the way the object pushes them until the flag has been down for
              `back_off_clear_s`, then hold. In the arm's plane the shoulder alone carries
              the upper arm, so there is no way round the object: the target is blocked.

    A contact after the stiffness is known goes straight to `follow`. The tracker sees the
    observer's link angles, contact flag and external torques and the estimator's outputs only.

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
        self._estimate_port = self.DeclareVectorInputPort("estimate", len(ESTIMATE_FIELDS))
        self._distance_port = self.DeclareVectorInputPort("contact_distance_m", 1)
        self._push_port = self.DeclareVectorInputPort("push_direction", 3)
        self._force_port = self.DeclareVectorInputPort("contact_force_n", 1)
        self._fault_port = self.DeclareVectorInputPort("fault", 1)
        self._declare_blocks(
            {"desired": n, "rate": n, "stiffness": n, "stage": 1, "press_sign": 1, "since": 1,
             "measure": 1, "following": 1, "indentation": 1, "force": 1, "distance": 1, "probe_end": 1, "follow_start": 1, "force_integral": 1, "push": 3, "over_limit": 1,
             "held_since": 1, "torque_sum": n, "finished": 1},
            initial={"desired": start_angles_rad, "stiffness": params.nominal_stiffness_nm_per_rad, "stage": FREE},
        )
        # The joints that carry the upper arm: those before the elbow that move.
        self._upper_arm = np.asarray(params.moving_joints, dtype=float) * (np.arange(n) < params.probe_joint)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        for port, block in (
            ("desired_angles_rad", "desired"),
            ("stiffness_nm_per_rad", "stiffness"),
            ("stage", "stage"),
            ("measure", "measure"),
            ("following", "following"),
            ("indentation_m", "indentation"),
            ("contact_force_n", "force"),
            ("contact_distance_m", "distance"),
            ("finished", "finished"),
        ):
            self._declare_block_output(port, block)

    def _class_stiffness(self, estimate, seconds_since_probe):
        """The class's stiffness, reached from the probe's by a geometric blend."""
        p = self._params
        target = stiffness_for_class(p.nominal_stiffness_nm_per_rad, bool(estimate[ESTIMATE["dangerous"]]))
        blend = np.clip(seconds_since_probe / p.stiffness_blend_s, 0.0, 1.0) if p.stiffness_blend_s > 0 else 1.0
        return p.probe_stiffness_nm_per_rad ** (1.0 - blend) * target**blend

    def _side_normal(self, link):
        """g = J_c^T n at the middle of the forearm, n its side's normal in the arm's plane."""
        elbow, tip = self._model.forearm_line_m(link)
        normal = cross([0.0, 1.0, 0.0], tip - elbow)
        _, J = self._model.forearm_point_jacobian(link, 0.5 * np.linalg.norm(tip - elbow))
        return contact_normal_in_joint_space(J, normal / np.linalg.norm(normal))

    def _along_outline(self, context, link, desired, estimate, stiffness, force, external, x, heading):
        """One step of following the outline, from the estimator's |F| (`force`, N) and the
        external torques (`external`, Nm): (the rate along it, the force loop's rate, |F|).
        Of the blocks `x` (updated), "distance" and "push" keep the contact's place and
        direction where the torques cannot tell them (the torque ratio near square, or a force
        too small for its direction to stand out of the sensors' errors), and "force_integral"
        the force loop's integral of its error; `heading` (or None) is the motion along the
        outline so far."""
        p = self._params
        distance = float(self._distance_port.Eval(context)[0])
        push = self._push_port.Eval(context)
        if p.normal_time_constant_s > 0 and np.linalg.norm(x["push"]) > 0:
            push = low_pass_direction(x["push"], push, self._period_s / p.normal_time_constant_s)
        known_place = x["distance"][0] > 0
        if known_place and abs(np.cos(link[p.probe_joint])) < p.min_localization_cos:
            distance = float(x["distance"][0])
        if known_place and force < p.release_force_fraction * p.force_setpoint_n:
            distance, push = float(x["distance"][0]), x["push"]
        x["distance"][0] = distance
        x["push"][:] = push
        _, J = self._model.forearm_point_jacobian(link, distance)
        g = contact_normal_in_joint_space(J, push) * p.moving_joints
        elbow_force = force_from_joint_torque_n(external, g, p.probe_joint)
        force = force if elbow_force is None else elbow_force
        toward = toward_target_rate(desired, p.target_rad, p.speed_rad_per_s)
        correction = np.zeros_like(desired)
        if toward @ g <= 0.0:  # the target lies beyond the object: hold the force on it
            k = series_contact_stiffness_n_per_m(estimate[ESTIMATE["object_stiffness_n_per_m"]], g, stiffness)
            correction = force_correction_rate(
                force, p.force_setpoint_n, g, k, p.force_time_constant_s, p.max_correction_rate_rad_per_s, x["force_integral"][0]
            )
            if np.linalg.norm(correction) < p.max_correction_rate_rad_per_s:  # no wind-up while clipped
                bound = 4.0 * p.force_time_constant_s * p.force_setpoint_n  # its term at most F_set
                x["force_integral"][0] = np.clip(x["force_integral"][0] + self._period_s * (force - p.force_setpoint_n), -bound, bound)
        else:
            x["force_integral"][0] = 0.0
        return tangential_rate(toward, g, heading), correction, force

    def _update(self, context, discrete_state):
        t = context.get_time()
        if t == 0.0:
            return  # the observers take their first sample now: hold until the next
        p = self._params
        x = self._read_blocks(context)
        contact = bool(self._contact_port.Eval(context)[0])
        estimate = self._estimate_port.Eval(context)
        force = float(self._force_port.Eval(context)[0])
        n = len(x["desired"])
        tick = _Tick(
            t=t,
            link=self._link_port.Eval(context),
            external=self._external_port.Eval(context),
            estimate=estimate,
            contact=contact,
            known=bool(estimate[ESTIMATE["done"]]),
            touching=contact and force >= p.release_force_fraction * p.force_setpoint_n,
            stage=int(x["stage"][0]),
            since=float(x["since"][0]),
            stiffness=x["stiffness"],
            force=force,
            wanted=np.zeros(n),
            correction=np.zeros(n),
        )
        # A stage entered from free takes its first step in the same tick; one entered from any
        # other stage, in the next.
        if tick.stage == FREE:
            self._free(tick, x)
        if tick.stage == BACK_OFF:
            self._back_off(tick, x)
        elif tick.stage == BLOCKED:
            self._blocked(tick, x)
        elif tick.stage == PROBE:
            self._probe(tick, x)
        elif tick.stage == FOLLOW:
            self._follow(context, tick, x)
        if self._fault_port.Eval(context)[0]:
            tick.stage = FAULT
        self._write(discrete_state, tick, x)

    def _elbow(self, x):
        """The elbow's unit rate that presses into the object (`press_sign`)."""
        elbow = np.zeros(len(x["desired"]))
        elbow[self._params.probe_joint] = x["press_sign"][0]
        return elbow

    def _free(self, tick, x):
        p, t = self._params, tick.t
        if tick.touching and tick.known:
            tick.stage, tick.since = FOLLOW, t
            x["follow_start"][0] = t
            tick.stiffness = self._class_stiffness(tick.estimate, t - x["probe_end"][0])
        elif tick.contact and not tick.known:
            tick.stage, tick.since = BACK_OFF, -1.0
            x["held_since"][0] = t
            x["torque_sum"][:] = 0.0
            x["press_sign"][0] = press_sign(tick.external, self._side_normal(tick.link), p.probe_joint)
        else:
            ease = np.clip((t - p.start_s) / p.start_ramp_s, 0.0, 1.0) if p.start_ramp_s > 0 else float(t >= p.start_s)
            speed = p.speed_rad_per_s if tick.known else p.approach_speed_rad_per_s
            tick.wanted = toward_target_rate(x["desired"], p.target_rad, speed * ease)

    @staticmethod
    def _released_for_s(tick):
        """Keeps the stage's timer `since` at the time the flag last dropped (-1 while it is up)
        and returns how long it has been down: None while it is up."""
        if tick.contact:
            tick.since = -1.0
            return None
        if tick.since < 0:
            tick.since = tick.t
        return tick.t - tick.since

    def _back_off(self, tick, x):
        p, t = self._params, tick.t
        tick.wanted = -p.speed_rad_per_s * self._elbow(x)
        if tick.contact and tick.since >= 0:  # the flag is up again after a break: start over
            x["held_since"][0] = t
            x["torque_sum"][:] = 0.0
        released_s = self._released_for_s(tick)
        if released_s is None:
            x["torque_sum"] += self._period_s * tick.external
            upper = np.linalg.norm(self._upper_arm * x["torque_sum"])
            if t - x["held_since"][0] >= p.upper_arm_confirm_s and on_upper_arm(
                abs(x["torque_sum"][p.probe_joint]), upper, p.upper_arm_torque_ratio
            ):
                tick.stage = BLOCKED
        elif released_s >= p.back_off_clear_s:
            tick.stage, tick.since = PROBE, t
            tick.stiffness = np.full_like(tick.stiffness, p.probe_stiffness_nm_per_rad)

    def _blocked(self, tick, x):
        """Away from the object the way its torques pushed the upper arm's joints over the
        back-off (their integral stops there), until the flag has been down long enough."""
        p = self._params
        released_s = self._released_for_s(tick)
        if released_s is None or released_s < p.back_off_clear_s:
            away = self._upper_arm * np.sign(x["torque_sum"])
            tick.wanted = p.speed_rad_per_s * away / max(np.linalg.norm(away), 1.0)

    def _probe(self, tick, x):
        if tick.known:
            tick.stage, tick.since = FOLLOW, tick.t
            x["probe_end"][0] = x["follow_start"][0] = tick.t
        else:
            tick.wanted = self._params.probe_speed_rad_per_s * self._elbow(x)

    def _follow(self, context, tick, x):
        p, t = self._params, tick.t
        tick.stiffness = self._class_stiffness(tick.estimate, t - x["probe_end"][0])
        if tick.contact and (tick.touching or t - tick.since < p.release_s):
            if tick.touching:
                tick.since = t
            heading = x["rate"] if t - x["follow_start"][0] >= p.heading_after_s else None
            tick.wanted, tick.correction, tick.force = self._along_outline(
                context, tick.link, x["desired"], tick.estimate, tick.stiffness, tick.force, tick.external, x, heading
            )
        elif t - tick.since >= p.release_s:
            tick.stage = FREE

    def _write(self, discrete_state, tick, x):
        """What every stage shares: the target check, the rate's lag and the desired angles'
        integral, the safety stop, the indentation; then all blocks out."""
        p, T = self._params, self._period_s
        desired, stage = x["desired"], tick.stage
        if stage in (FREE, FOLLOW) and np.all(np.abs(desired - p.target_rad) < p.target_tolerance_rad) and np.all(
            np.abs(tick.link - p.target_rad) < p.target_tolerance_rad
        ):
            stage = REACHED
        lag = min(1.0, T / p.rate_time_constant_s) if p.rate_time_constant_s > 0 else 1.0
        rate = x["rate"] + lag * (tick.wanted - x["rate"])
        force = tick.force if tick.contact and stage in (PROBE, FOLLOW) else 0.0
        if np.max(np.abs(tick.external)) > p.safety_torque_nm:
            x["over_limit"][0] += T
            if x["over_limit"][0] >= p.safety_time_s and stage != REACHED:
                stage = FAULT
        else:
            x["over_limit"][0] = 0.0
        if stage == FAULT:
            if x["stage"][0] != FAULT:  # entered now: hold here, soft
                desired = tick.link
                tick.stiffness = p.fault_stiffness_ratio * np.asarray(p.nominal_stiffness_nm_per_rad, dtype=float)
            else:
                tick.stiffness = x["stiffness"]
            rate, tick.correction, force = np.zeros_like(rate), np.zeros_like(rate), 0.0
        if tick.known:
            x["indentation"][0] = indentation_from_estimate_m(force, tick.estimate)
        steady = abs(force - p.force_setpoint_n) <= p.steady_force_fraction * p.force_setpoint_n
        x.update(
            desired=desired + T * (rate + tick.correction),
            rate=rate,
            stiffness=tick.stiffness,
            stage=float(stage),
            since=tick.since,
            measure=float(stage == PROBE),
            following=float(stage == FOLLOW and tick.contact and steady),
            force=force,
            force_integral=x["force_integral"] if stage == FOLLOW else 0.0,
            finished=float(task_finished(stage, tick.since, tick.t, p.back_off_clear_s)),
        )
        self._write_blocks(discrete_state, x)

