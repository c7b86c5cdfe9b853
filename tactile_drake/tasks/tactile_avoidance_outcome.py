"""How a tactile avoidance ended and whether it did its job, from its stages and its summary:
plain functions that the task's summary and the robustness study's report use."""

import numpy as np

from tactile_drake.control.contour_state import BLOCKED, FAULT, LED_AWAY
from tactile_drake.perception.arm_model import ArmModel


# What a successful avoidance keeps to (the robustness study's criteria): the outline found, both
# the fitted contour and the raw contact points, within this of the true surface ...
SURFACE_TOLERANCE_M = 0.005
# ... and a blocked arm holding off the object with no more than the set force and this.
BLOCKED_HOLD_MARGIN_N = 1.0


def avoidance_success(summary: dict):
    """Whether an avoidance did its job, from its summary: reached after touching, with the
    fitted contour and the raw points within SURFACE_TOLERANCE_M of the surface; or blocked by
    its upper arm, or led away by the outline, and holding with no more than the set force and
    BLOCKED_HOLD_MARGIN_N.
    None where the arm never touched anything (nothing was avoided); False otherwise.

    A reach that only brushed past the object (`avoidance_outcome`) has no outline to score: it
    succeeds by reaching; the sweep report counts such runs apart, by their outcome."""
    outcome = summary["avoidance_outcome"]
    if outcome == "untouched":
        return None
    if outcome == "brushed_past":
        return True
    if outcome == "reached":
        errors = (summary.get("contour_error_max_m"), summary.get("contour_raw_error_max_m"), summary.get("contact_points_error_max_m"))
        return all(e is not None and e <= SURFACE_TOLERANCE_M for e in errors)
    if outcome == "blocked" and summary["target_blocked_by"] in ("upper_arm", "contour_leads_away"):
        return summary["final_contact_force_n"] <= summary["contact_force_setpoint_n"] + BLOCKED_HOLD_MARGIN_N
    return False


def holding_turn_deg(model: ArmModel, link_angles_rad, holding) -> float:
    """How far the forearm turned, in degrees, over the samples where `holding` (the force loop
    holding the object): the angles between the forearm's axes at successive such samples."""
    index = np.flatnonzero(holding)
    if len(index) < 2:
        return 0.0
    index = index[:: max(1, len(index) // 500)]  # every few ms is enough for a turn of degrees
    axes = []
    for i in index:
        elbow, tip = model.forearm_line_m(link_angles_rad[i])
        axes.append((tip - elbow) / np.linalg.norm(tip - elbow))
    axes = np.asarray(axes)
    consecutive = np.diff(index) == np.diff(index).min()  # across a gap in the holding, no turn
    cosines = np.clip(np.sum(axes[1:] * axes[:-1], axis=1), -1.0, 1.0)
    return float(np.degrees(np.arccos(cosines[consecutive]).sum()))


def avoidance_outcome(stage, fault_detected: bool, target_reached: bool, noticed: bool) -> tuple:
    """How an avoidance ended, from the tracker's stages (`stage`, one per sample) and what the
    fault monitor saw: (outcome, what blocked the target or None).

    fault_stop   the fault monitor judged a sensor broken (the tracker then holds, softly);
    blocked      the target cannot be reached: the first contact was on the upper arm
                 (`upper_arm`), the outline led the arm away from the target
                 (`contour_leads_away`: the tracker's led_away stage), or the contact's torque
                 passed the tracker's safety limit with every sensor healthy (`force_limit`: the
                 arm stops rather than press on);
    reached      the target reached after the arm met the obstacle (`noticed`: its contact
                 flag took the tracker out of free motion);
    brushed_past reached so, but the force loop held the object over less of the forearm's turn
                 than the lines of one contact point span (PAIR_TURN_RAD) and no point was made:
                 the target's way left the object at once, and there is no outline to trace
                 (the summary sets it from `reached`, `holding_turn_deg` and the points);
    untouched    the target reached without the arm noticing a contact: the obstacle was not in
                 the way, or grazed under the detection threshold (`max_contact_force_n` says);
    not_reached  none of these: the run ended, or timed out, short of the target.
    """
    if fault_detected:
        return "fault_stop", None
    if (stage == BLOCKED).any():
        return "blocked", "upper_arm"
    if (stage == LED_AWAY).any():
        return "blocked", "contour_leads_away"
    if (stage == FAULT).any():
        return "blocked", "force_limit"
    if target_reached:
        return ("reached" if noticed else "untouched"), None
    return "not_reached", None
