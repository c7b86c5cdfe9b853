"""The contour tracker's parameters (`ContourTrackerParams`): how fast it moves, what force it
holds, and the times, fractions and limits by which the stage machine
(`tactile_drake.control.contour_stages`) passes from one stage to the next. Plain data."""

import dataclasses

import numpy as np



@dataclasses.dataclass(frozen=True)
class ContourTrackerParams:
    """How the tracker moves (all angles in radians)."""

    target_rad: np.ndarray  # link angles to reach, per joint
    moving_joints: np.ndarray  # 1 for the joints that move (others hold their start), per joint
    speed_rad_per_s: float  # joint-space speed of the following and of the free motion after it
    approach_speed_rad_per_s: float  # joint-space speed of the free motion until the first contact
    force_setpoint_n: float  # |F| held while following the outline
    nominal_stiffness_nm_per_rad: np.ndarray  # joint impedance before and against safe objects
    probe_joint: int  # the joint that probes: the arm's pressing joint (the elbow, `ArmDescription`)
    # In the fault stage (the safety limit, or the fault monitor's flag) the arm holds where it is
    # with this share of the nominal joint stiffness: it gives way, and pushes nothing further
    # (the arm's `MotorLoopGains.safe_stop_stiffness_ratio`, as its motor loops' own).
    fault_stiffness_ratio: float
    start_s: float = 0.1  # hold still this long first (the observers tare)
    start_ramp_s: float = 0.5  # then ease the free motion's speed in over this long
    probe_speed_rad_per_s: float = np.radians(3.0)  # the stiffness probe's elbow speed (seed Fig. 3)
    # The estimator measures once the probing joint's rate is within this fraction of the probe
    # speed (`probe_settled`).
    probe_settle_fraction: float = 0.1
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
    # from two lines at different indentations is off along the line) ...
    steady_force_fraction: float = 0.2
    # ... or while the indentation at |F| is within this of the one at the set value, by the
    # estimate's contact law: against a stiff object a force off its set value hardly moves the
    # surface, and the pair of lines 2 degrees apart (PAIR_TURN_RAD) that makes a point moves by
    # this over sin(2 deg), 2.9 mm.
    steady_indentation_m: float = 1e-4
    # A contact flag held without a break for this long while backing off with the elbow, the
    # elbow's external torque under this share of the upper arm's joints' (both integrated over
    # that time), is on the upper arm: backing off relieves a forearm contact, and its flag
    # drops or flickers as the force fades (a forearm contact on sponge in the reach into a box,
    # flickering, had its elbow's integral cancel out).
    upper_arm_confirm_s: float = 0.3
    # Backing off relieves the contact: an impact's force peaks within the lag's 0.1 s, while the
    # elbow turns out by well under a degree. Where, once the elbow has turned out by this much,
    # the force is over both its peak until then and `back_off_force_rise_n`, the elbow presses
    # in instead (a first touch whose torques misled `press_sign`): its way turns round, once.
    back_off_check_rad: float = np.radians(1.5)
    back_off_force_rise_n: float = 1.0
    upper_arm_torque_ratio: float = 0.05
    safety_torque_nm: float = 2.5  # a larger external torque at any joint stops the arm (fault) ...
    safety_time_s: float = 0.02  # ... when it lasts this long (an impact's spike does not)
    target_tolerance_rad: float = 0.01  # desired and measured angles this near the target: reached
    # Following ends in led_away where the desired angles have come this much further from the
    # target (joint-space norm) than the nearest they came while following: the outline leads
    # away from the target, which a bug algorithm's kept heading would follow round for ever.
    lead_away_rad: float = np.radians(20.0)
