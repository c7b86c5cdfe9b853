"""Each sensor fault on the tactile avoidance task, end to end: the shipped
wooden log (examples/scenarios/avoid_cylinder.yaml), the fault injected on the elbow at 7.5 s,
while the probe presses the forearm into the log at 3 deg/s with its stiff impedance (the force
at 0.8 N and rising to 3 N). The fault monitor must name the fault after it begins, the
tracker and the impedance stop safely (status fault_stop), and the true contact force (the
truth's, read here for the score only) stay under 10 N throughout, grow no further after the
stop and fall as the soft hold gives way. The run ends a settle time
after the stop, about 9 s in. The rest of the kinds run in the full tier."""

import numpy as np
import pytest

from tactile_drake.control.contour_state import FAULT
from tactile_drake.core.scenario import FaultSpec
from tactile_drake.tasks.scenario_file import load_scenario
from tactile_drake.core.scoring import true_force_n
from tactile_drake.runs.runner import run

from conftest import ROOT, full_tier_except

AVOIDANCE = ROOT / "examples" / "scenarios" / "avoid_cylinder.yaml"
START_S = 7.5  # the probe presses the forearm into the log (it touches again at 7.25 s)
ELBOW = 3
# Each kind with how soon (s) the monitor must name it: the signatures within tens of
# milliseconds; a drift of 1 N m/s once it passes the motor residual's bound (0.21 N m at the
# elbow) through its 50 ms lag; dropped samples once the share of repeats has risen.
KINDS = {
    "stuck": 0.1,
    "zero": 0.1,
    "bias_drift": 0.4,
    "noise": 0.1,
    "encoder_stop": 0.2,
    "dropped": 0.3,
    "saturation": 0.05,
}


@pytest.mark.parametrize("kind", full_tier_except(tuple(KINDS), "stuck", "bias_drift", "encoder_stop"))
def test_a_sensor_fault_ends_in_a_safe_stop(kind, tmp_path):
    scenario = load_scenario(AVOIDANCE)
    scenario.faults = [FaultSpec(kind=kind, joint=ELBOW, start_s=START_S)]
    result = run(scenario, tmp_path, progress=False, plots=False)
    summary, log = result.summary, result.log
    assert summary["status"] == "fault_stop"
    assert summary["fault_detected"] == kind
    assert summary["fault_detected_joint"] == ELBOW
    assert START_S <= summary["fault_detected_time_s"] <= START_S + KINDS[kind]
    assert summary["faults_injected"] == [{"kind": kind, "joint": ELBOW, "start_s": START_S, "drift_rate_nm_per_s": 1.0, "noise_factor": 10.0, "drop_fraction": 0.5}]
    # The true force: under 10 N throughout; after the stop it grows by no more than what the
    # motion under way carries on (the arm pushes no further; the most, 0.4 N, where the stopped
    # encoder had hidden 20 ms of the probe's push), then falls as the soft hold gives way.
    force, t = true_force_n(log), log["time_s"]
    assert force.max() < 10.0
    at_stop = int(np.searchsorted(t, summary["fault_detected_time_s"]))
    assert force[at_stop:].max() <= force[at_stop] + 0.5
    assert force[-1] < 0.5 * force[at_stop]
    stage = log["stage"][:, 0]
    assert (stage == FAULT).any() and (stage[np.argmax(stage == FAULT) :] == FAULT).all()
    # A settle time after the stop the run ends, the arm at rest.
    assert summary["end_time_s"] < summary["fault_detected_time_s"] + 1.1


@pytest.mark.full
@pytest.mark.parametrize("scenario_name, start_s", [("press_sponge.yaml", 2.5), ("stiffness_probe_wood.yaml", 3.0)])
def test_the_press_and_the_probe_stop_on_a_fault(scenario_name, start_s, tmp_path):
    """The press holding the sponge and the probe pressing into the wooden post, the elbow's
    reading stuck: named, the controller's fault stage, the force under 10 N and no higher
    after the stop than the motion under way carries on."""
    scenario = load_scenario(ROOT / "examples" / "scenarios" / scenario_name)
    scenario.faults = [FaultSpec(kind="stuck", joint=ELBOW, start_s=start_s)]
    result = run(scenario, tmp_path, progress=False, plots=False)
    summary, log = result.summary, result.log
    assert (summary["status"], summary["fault_detected"], summary["fault_detected_joint"]) == ("fault_stop", "stuck", ELBOW)
    assert start_s <= summary["fault_detected_time_s"] <= start_s + KINDS["stuck"]
    force, t = true_force_n(log), log["time_s"]
    at_stop = int(np.searchsorted(t, summary["fault_detected_time_s"]))
    assert force.max() < 10.0 and force[at_stop:].max() <= force[at_stop] + 0.5
