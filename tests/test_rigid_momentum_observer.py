"""The rigid arm's momentum observer (perception/rigid_momentum_observer.py) on the Franka Panda
from its own model file: its formulas against numbers, and the observer inside a small diagram
(the arm held by a PD with model gravity, joint-torque sensors, encoders, a push on one link)
against the plant's truth.

Tolerances: before the push, no flag; 0.3 s after it (7.5 time constants of K = 25 1/s) the
residual within each joint's threshold of J^T F (the plant's Jacobian at the push point, the
truth); the flag within 30 ms; the touched link the pushed one. With the model's links off by
10 % (masses) and 5 % (centres of mass), the threshold that allows for that error raises no flag
before the push, the held arm's tared detector names the pushed link where that threshold alone
would name one nearer the base, and the threshold from the noise alone flags the free arm.
"""

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import AddMultibodyPlant, ExternallyAppliedSpatialForce
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from tactile_drake.arms import arm_description
from tactile_drake.arms.panda import PANDA_TORQUE_LIMITS_NM
from tactile_drake.arms.parse import add_arm, exclude_self_collisions
from tactile_drake.arms.rigid import rigid_arm
from tactile_drake.hardware.direct_drive_encoders import joint_encoders
from tactile_drake.hardware.sensor_model import TorqueSensorModel
from tactile_drake.perception.rigid_arm_dynamics import RigidArmDynamics
from tactile_drake.perception.rigid_momentum_observer import (
    REST_TIME_S,
    HeldArmTare,
    RigidMomentumObserver,
    detection_threshold_nm,
    held_arm_step,
    lagged_model_bound_nm,
    model_error_bound_nm,
    momentum_noise_nm_s,
    residual_noise_nm,
    rest_time_s,
    tare_step,
    tared_noise_nm,
    tared_threshold_nm,
    touched_link,
)
from tactile_drake.tasks.contact_isolation import add_hold, add_joint_torque_sensors
from tactile_drake.tasks.contact_isolation_spec import ContactIsolationSpec


POSE_RAD = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.7, 0.8])
KP = np.array([600.0, 600.0, 600.0, 600.0, 250.0, 150.0, 50.0])
KD = np.array([50.0, 50.0, 50.0, 20.0, 20.0, 20.0, 10.0])
SENSORS = TorqueSensorModel(full_scale_nm=np.array(PANDA_TORQUE_LIMITS_NM), nonlinearity_fraction=0.001, noise_fraction=0.0005, quantization_bits=16)
ANGLE_RESOLUTION_RAD, VELOCITY_RESOLUTION_RAD_PER_S = 2 * np.pi / 2**19, 1e-3
PUSH_TIME_S = 1.0


# --- Formulas -------------------------------------------------------------------------------


def test_residual_noise_is_the_ar1_processes():
    """sigma_r^2 = (K T sigma_tau^2 + 2 K^2 sigma_p^2) / (2 - K T), against the recursion
    r_k = (1 - K T) r_(k-1) - K T n_k + K (nu_k - nu_(k-1)) run on 200 000 samples; and by hand,
    K = 25 1/s, T = 1 ms, sigma_tau = 0.1 N m, sigma_p = 0: sqrt(0.025 * 0.01 / 1.975) = 0.01125."""
    assert residual_noise_nm(0.1, 0.0, 25.0, 0.001) == pytest.approx(0.011251, rel=1e-4)
    rng = np.random.default_rng(5)
    K, T, sigma_tau, sigma_p = 25.0, 0.001, 0.04, 0.002
    n, nu = rng.normal(0, sigma_tau, 200_000), rng.normal(0, sigma_p, 200_000)
    r, previous, samples = 0.0, 0.0, []
    for n_k, nu_k in zip(n, nu):
        r = (1 - K * T) * r - K * T * n_k + K * (nu_k - previous)
        previous = nu_k
        samples.append(r)
    assert np.std(samples[1000:]) == pytest.approx(residual_noise_nm(sigma_tau, sigma_p, K, T), rel=0.02)
    with pytest.raises(ValueError, match="stable"):
        residual_noise_nm(0.1, 0.0, 2500.0, 0.001)


def test_momentum_noise_and_the_model_bound_by_hand():
    M = np.array([[2.0, 0.5], [0.5, 1.0]])
    np.testing.assert_allclose(momentum_noise_nm_s(M, 0.01), [0.01 * np.sqrt(4.25), 0.01 * np.sqrt(1.25)])
    # Two links: g_1 = (3, 0) and g_2 = (-1, 2) N m; masses off by 10 % and -20 %, centres by 5 % and 0:
    # factors 1.1 * 1.05 - 1 = 0.155 and 0.2; bound = 0.155 |g_1| + 0.2 |g_2| = (0.665, 0.4).
    np.testing.assert_allclose(model_error_bound_nm([[3.0, 0.0], [-1.0, 2.0]], [0.1, -0.2], [0.05, 0.0]), [0.665, 0.4])
    np.testing.assert_allclose(detection_threshold_nm([0.01, 0.02], [0.1, 0.0]), [0.16, 0.12])


def test_touched_link_is_the_most_distal_joint_over_its_threshold():
    threshold = np.full(7, 0.1)
    assert touched_link(np.zeros(7), threshold) == -1
    assert touched_link([0.5, 0.3, 0.0, 0.2, 0.05, 0.0, 0.0], threshold) == 3
    assert touched_link([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.2], threshold) == 6


def test_the_models_error_is_the_stated_one():
    """Every link 10 % heavier, no centre error: at rest the model holds a torque off by exactly
    10 % of the links' own (the per-link torques, their bodies alone); the hand, welded to link 7,
    keeps its mass, so the whole g moves by less than 10 % of itself at the wrist. Centres of mass
    5 % further out as well: the difference stays within the bound of `model_error_bound_nm`."""
    exact = RigidArmDynamics("panda")
    G = exact.gravity_by_link_nm(POSE_RAD)
    g = exact.terms(POSE_RAD, np.zeros(7))[2]
    heavier = RigidArmDynamics("panda", mass_error=[0.1] * 7).terms(POSE_RAD, np.zeros(7))[2]
    np.testing.assert_allclose(heavier - g, 0.1 * G.sum(axis=0), atol=1e-12)
    assert np.abs(heavier - g).max() > 0.5
    both = RigidArmDynamics("panda", mass_error=[0.1] * 7, com_error=[0.05] * 7).terms(POSE_RAD, np.zeros(7))[2]
    bound = model_error_bound_nm(G, [0.1] * 7, [0.05] * 7)
    assert np.all(np.abs(both - g) <= bound + 1e-12) and np.abs(both - g).max() > np.abs(heavier - g).max()


def test_the_tared_detectors_noise_and_threshold_by_hand():
    # K = 25 1/s, tau = 0.2 s: sigma of r - tare = sigma_r sqrt(25 / (5 + 25))
    assert tared_noise_nm([0.01, 0.02], 25.0, 0.2) == pytest.approx(np.array([0.01, 0.02]) * np.sqrt(25.0 / 30.0))
    G = np.array([[0.0, 2.0], [0.0, 1.0]])  # link 1 holds 2 N m at joint 2, link 2 1 N m
    same = tared_threshold_nm([0.01, 0.01], G, G, [0.05, 0.05], [0.0, 0.0], [0.02, 0.02], 25.0)
    assert same == pytest.approx(6 * 0.01 * np.sqrt(25.0 / 30.0) + 0.02)  # no change since the tare: no model term
    moved = tared_threshold_nm([0.01, 0.01], G, G - np.array([[0.0, 0.4], [0.0, 0.0]]), [0.05, 0.05], [0.0, 0.0], [0.02, 0.02], 25.0)
    assert moved - same == pytest.approx([0.0, 0.05 * 0.4])  # link 1's weight torque changed by 0.4 N m


def test_the_tare_follows_the_residual_while_no_contact_and_holds_under_one():
    tare, G = np.zeros(2), np.zeros((2, 2))
    tare, G = tare_step(tare, G, np.array([1.0, -1.0]), np.ones((2, 2)), False, 0.25)
    assert tare == pytest.approx([0.25, -0.25]) and G == pytest.approx(np.full((2, 2), 0.25))
    held = tare_step(tare, G, np.array([9.0, 9.0]), np.zeros((2, 2)), True, 0.25)
    assert held[0] == pytest.approx([0.25, -0.25]) and held[1] == pytest.approx(G)
    assert rest_time_s(0.5, [0.01, -0.02], 0.001) == pytest.approx(0.501) and rest_time_s(0.5, [0.01, 0.2], 0.001) == 0.0


def test_the_model_bound_in_motion_is_each_links_share_of_the_inverse_dynamics_through_the_lag():
    import pinocchio as pin

    dynamics = RigidArmDynamics("panda")
    q, v, a = POSE_RAD, np.linspace(-1.0, 1.0, 7), np.linspace(2.0, -2.0, 7)
    by_link = dynamics.inverse_dynamics_by_link_nm(q, v, a)
    assert np.allclose(dynamics.inverse_dynamics_by_link_nm(q, np.zeros(7), np.zeros(7)), dynamics.gravity_by_link_nm(q))  # at rest: the weights
    # link 4's mass 10 % heavier (its centre of mass kept): the arm's M a + C v + g grows by 10 % of link 4's share
    heavier = RigidArmDynamics("panda", [0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0])
    whole = pin.rnea(dynamics.model, dynamics.model.createData(), q, v, a)
    assert pin.rnea(heavier.model, heavier.model.createData(), q, v, a) - whole == pytest.approx(0.1 * by_link[3], abs=1e-9)
    assert np.abs(by_link[3]).max() > 0.1
    # through the residual's lag: b_k = (1 - K T) b_(k-1) + K T bound_k
    assert lagged_model_bound_nm([1.0, 0.0], [0.0, 2.0], 25.0, 0.001) == pytest.approx([0.975, 0.05])


def test_the_held_arm_detector_arms_at_rest_serves_its_contact_and_holds_its_tare():
    n, T, gain = 2, 0.001, 0.005
    threshold = np.array([0.1, 0.1])
    still, none = np.zeros(n), np.zeros(n, dtype=bool)
    state = HeldArmTare(np.zeros(n), np.zeros((n, n)), REST_TIME_S - 1.5 * T, False, none)
    # not yet rested: a step of 0.3 N m is not the tared detector's, and the tare takes it in
    state, flags = held_arm_step(state, [0.3, 0.0], np.zeros((n, n)), still, none, False, threshold, T, gain)
    assert not flags.any() and not state.serves and state.tare_nm == pytest.approx([0.3 * gain, 0.0])
    # rested now: the same residual is over the tared threshold; it serves, and the tare holds
    state, flags = held_arm_step(state, [0.3, 0.0], np.zeros((n, n)), still, none, False, threshold, T, gain)
    assert list(flags) == [True, False] and state.serves and state.tare_nm == pytest.approx([0.3 * gain, 0.0])
    # moving while flagged: still armed (it serves its contact); the flag falls below half the threshold
    state, flags = held_arm_step(state, [0.3, 0.0], np.zeros((n, n)), np.array([1.0, 0.0]), none, True, threshold, T, gain)
    assert flags.any() and state.serves and state.rest_s == 0.0
    state, flags = held_arm_step(state, [0.04, 0.0], np.zeros((n, n)), still, none, True, threshold, T, gain)
    assert not flags.any() and not state.serves
    # a contact the first detector flags while the arm moves: the tare does not serve it
    moving = HeldArmTare(np.zeros(n), np.zeros((n, n)), 0.0, False, none)
    moving, flags = held_arm_step(moving, [2.0, 0.0], np.zeros((n, n)), np.array([0.5, 0.0]), np.array([True, False]), False, threshold, T, gain)
    assert flags[0] and not moving.serves and moving.tare_nm == pytest.approx([0.0, 0.0])


# --- The observer in a small diagram ---------------------------------------------------------


class StepPush(LeafSystem):
    """From `start_s` on, the force `force_W` (N, world frame) on `body` at `p_B` (m, its frame)."""

    def __init__(self, body, p_B, force_W, start_s):
        super().__init__()
        self._push = ExternallyAppliedSpatialForce()
        self._push.body_index, self._push.p_BoBq_B = body.index(), np.asarray(p_B, dtype=float)
        self._force, self._start = np.asarray(force_W, dtype=float), start_s
        self.DeclareAbstractOutputPort("forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]), self._calc)

    def _calc(self, context, output):
        self._push.F_Bq_W = SpatialForce(np.zeros(3), self._force if context.get_time() >= self._start else np.zeros(3))
        output.set_value([self._push])


def held_panda_with_push(link: str, p_B, force_W, dynamics: RigidArmDynamics, model_error=((), ()), duration_s: float = 1.4):
    """Simulates the Panda held at POSE_RAD, pushed on `link` from PUSH_TIME_S; returns the log and
    the plant's J^T F at the end (the truth)."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(arm_description("panda").default_plant_config(), builder)
    instance = add_arm(plant, "panda")
    exclude_self_collisions(plant, scene_graph, instance)
    plant.Finalize()
    plant.SetDefaultPositions(instance, POSE_RAD)
    arm = rigid_arm(plant, instance)
    encoders = builder.AddSystem(joint_encoders(arm, ANGLE_RESOLUTION_RAD, VELOCITY_RESOLUTION_RAD_PER_S))
    builder.Connect(plant.get_state_output_port(), encoders.GetInputPort("plant_state"))
    # The task's hold (a PD with the model file's gravity, C++) and joint-torque sensors.
    torque = add_hold(builder, "panda", ContactIsolationSpec(stiffness_nm_per_rad=list(KP), damping_nm_s_per_rad=list(KD)), encoders, POSE_RAD)
    builder.Connect(torque.get_output_port(), plant.get_actuation_input_port())
    sensors = add_joint_torque_sensors(builder, plant.get_net_actuation_output_port(instance), SENSORS, 0.001)
    observer = builder.AddSystem(RigidMomentumObserver(
        dynamics, SENSORS.noise_fraction * SENSORS.full_scale_nm, VELOCITY_RESOLUTION_RAD_PER_S / np.sqrt(12.0), model_error,
        sensor_bias_nm=SENSORS.nonlinearity_fraction * SENSORS.full_scale_nm,
    ))
    builder.Connect(encoders.GetOutputPort("joint_angles_rad"), observer.GetInputPort("joint_angles_rad"))
    builder.Connect(encoders.GetOutputPort("joint_velocities_rad_per_s"), observer.GetInputPort("joint_velocities_rad_per_s"))
    builder.Connect(sensors.GetOutputPort("measured_torque_nm"), observer.GetInputPort("measured_torque_nm"))
    body = plant.GetBodyByName(link, instance)
    push = builder.AddSystem(StepPush(body, p_B, force_W, PUSH_TIME_S))
    builder.Connect(push.get_output_port(), plant.get_applied_spatial_force_input_port())
    loggers = {name: LogVectorOutput(observer.GetOutputPort(name), builder, 0.001) for name in ("external_torque_nm", "threshold_nm", "contact", "touched_link")}
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(duration_s)
    root = simulator.get_context()
    plant_context = plant.GetMyContextFromRoot(root)
    J = plant.CalcJacobianTranslationalVelocity(plant_context, JacobianWrtVariable.kV, body.body_frame(), np.asarray(p_B, dtype=float), plant.world_frame(), plant.world_frame())
    log = {name: logger.FindLog(root).data().T for name, logger in loggers.items()}
    log["time_s"] = loggers["contact"].FindLog(root).sample_times()
    return log, J[:, arm.v].T @ np.asarray(force_W, dtype=float)


@pytest.mark.parametrize("link, index, p_B, force_W", [
    # 15 N pushes, 8 cm out along each link's x: 3.65 and 1.20 N m at joints 2 and 4; 6.28,
    # -6.99 and -1.19 N m at joints 2, 4 and 6 (J^T F at the pose).
    ("panda_link4", 3, [0.08, 0.0, 0.0], [15.0, 0.0, 0.0]),
    ("panda_link6", 5, [0.08, 0.0, 0.0], [0.0, 0.0, -15.0]),
])
def test_a_push_is_seen_on_its_link_and_its_torques_match_the_truth(link, index, p_B, force_W):
    log, truth = held_panda_with_push(link, p_B, force_W, RigidArmDynamics("panda"))
    t, r, threshold = log["time_s"], log["external_torque_nm"], log["threshold_nm"]
    before = (t > 0.1) & (t < PUSH_TIME_S)
    assert not log["contact"][before].any()
    settled = t >= PUSH_TIME_S + 0.3
    assert np.all(np.abs(r[settled] - truth) <= threshold[settled])
    assert np.abs(truth).max() > 5 * threshold[-1].max()  # the push is well over the noise
    flagged = t[(t >= PUSH_TIME_S) & (log["contact"][:, 0] > 0)]
    assert flagged.size and flagged[0] - PUSH_TIME_S <= 0.03
    assert np.all(log["touched_link"][settled, 0] == index)


def test_the_threshold_allows_for_the_models_stated_error():
    """The observer's model with masses off by +-10 % and centres of mass by +-5 % (alternating).
    Its residual on the free, held arm is off by up to 0.56 N m (joints 2 and 4). Its threshold,
    told that tolerance, rises to about 3 N m there (the bound adds each link's share at its
    worst sign) and raises no flag before the push. The push's 3.65 N m at joint 2 is over it;
    its 1.2 N m at joint 4 is within what the model cannot tell from its own error, so that
    threshold alone would name link 2, nearer the base than the pushed link 4. But the arm has
    rested since the start (REST_TIME_S before the push): the tared detector, which needs only
    the error's change since its tare, sees joint 4 too and names link 4. Told no tolerance
    (noise alone), the observer flags the free arm."""
    error = ([0.1, -0.1, 0.1, -0.1, 0.1, -0.1, 0.1], [0.05, -0.05, 0.05, -0.05, 0.05, -0.05, 0.05])
    dynamics = RigidArmDynamics("panda", *error)
    log, _ = held_panda_with_push("panda_link4", [0.08, 0.0, 0.0], [15.0, 0.0, 0.0], dynamics, model_error=error)
    t = log["time_s"]
    before = (t > 0.1) & (t < PUSH_TIME_S)
    assert not log["contact"][before].any()
    assert 0.3 < np.abs(log["external_torque_nm"][before]).max() < np.abs(log["threshold_nm"][before]).max()
    assert PUSH_TIME_S >= REST_TIME_S + 0.1
    pushed = t >= PUSH_TIME_S + 0.3
    assert np.all(np.abs(log["external_torque_nm"][pushed, 3]) < log["threshold_nm"][pushed, 3])  # under the first threshold
    assert np.all(np.abs(log["external_torque_nm"][pushed, 1]) > log["threshold_nm"][pushed, 1])
    assert np.all(log["touched_link"][pushed, 0] == 3)
    log, _ = held_panda_with_push("panda_link4", [0.08, 0.0, 0.0], [15.0, 0.0, 0.0], dynamics, duration_s=0.6)
    assert log["contact"][log["time_s"] > 0.1].any()
