"""Sensor faults, piece by piece: what each fault does to a reading and what
the monitor's formulas give, against hand-worked numbers; the injection block and the monitor
each in a small diagram; the scenario's `faults:` section and its errors. The faults end to end,
on the avoidance task, are in test_fault_stop.py."""

import math

import numpy as np
import pytest
from pydrake.common import RandomDistribution, RandomGenerator
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, Gain, RandomSource, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from tactile_drake.arms.tsetserukou import TSETSERUKOU_JOINTS
from tactile_drake.core.scenario import FaultSpec, ScenarioError
from tactile_drake.tasks.scenario_file import load_scenario_text
from tactile_drake.hardware.sensor_fault_injector import SensorFaults
from tactile_drake.hardware.sensor_faults import (
    dropped,
    drifted_nm,
    fault_code,
    fault_name,
    fault_random,
    faulty_torque_nm,
    noisier_nm,
    saturated_nm,
)
from tactile_drake.hardware.sensor_model import TorqueSensorModel, quantize
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.fault_detection import (
    detect_step,
    detection_limits,
    held_drive_nm,
    initial_state,
    motor_residual_step,
    repeat_probability,
    second_difference_variance,
)
from tactile_drake.perception.fault_monitor import FaultMonitor, fault_detection_params, motor_inertia_and_damping

FULL_SCALE = TSETSERUKOU_JOINTS.sensor_full_scale_nm
SENSOR = TorqueSensorModel(full_scale_nm=FULL_SCALE)
MODEL = ArmModel("tsetserukou")
PARAMS = fault_detection_params(MODEL, SENSOR, 0.001)
LIMITS = detection_limits(PARAMS)
POSE = np.radians([30.0, 0.0, 0.0, 60.0])  # the forearm's weight on the elbow: 0.9 N m
ELBOW = np.array([0.0, 0.0, 0.0, 1.0])


# --- what a fault does to one sample ---------------------------------------------------------


def test_each_fault_on_one_sample():
    spec = FaultSpec(kind="bias_drift", joint=3, start_s=2.0, drift_rate_nm_per_s=0.5, noise_factor=10.0, drop_fraction=0.3)
    sensor = (4.5, 0.002, 0.0)  # full scale, rated noise, no ADC step
    draw = lambda: np.random.default_rng(0)  # noqa: E731
    # 1.5 s after the start a 0.5 N m/s drift has added 0.75 N m.
    assert drifted_nm(1.0, 0.5, 2.0, 3.5) == pytest.approx(1.75)
    assert faulty_torque_nm("bias_drift", 1.0, 0.9, 3.5, 2.0, spec, sensor, draw) == pytest.approx(1.75)
    assert faulty_torque_nm("stuck", 1.0, 0.9, 3.5, 2.0, spec, sensor, draw) == 0.9
    assert faulty_torque_nm("zero", 1.0, 0.9, 3.5, 2.0, spec, sensor, draw) == 0.0
    # Ten times the rating in all: sqrt(10^2 - 1) = 9.95 times it added, 0.0199 N m for a unit draw.
    assert noisier_nm(0.1, 0.002, 10.0, 1.0, 0.0) == pytest.approx(0.1 + math.sqrt(99.0) * 0.002)
    assert noisier_nm(0.1, 0.002, 10.0, 1.0, 0.01) == pytest.approx(0.12)  # re-quantised
    # The rail, with the sign the reading had.
    assert saturated_nm(-0.3, 4.5) == -4.5 and saturated_nm(0.0, 4.5) == 4.5
    assert dropped(0.3, 0.29) and not dropped(0.3, 0.31)
    with pytest.raises(ValueError):
        faulty_torque_nm("encoder_stop", 1.0, 0.9, 3.5, 2.0, spec, sensor, draw)


def test_the_fault_codes_name_the_kinds():
    assert fault_code(None) == 0 and fault_name(0) is None
    assert fault_name(fault_code("encoder_stop")) == "encoder_stop"


def test_the_faults_draws_are_seeded():
    assert fault_random(3, 0, 17).random() == fault_random(3, 0, 17).random()
    assert fault_random(3, 0, 17).random() != fault_random(4, 0, 17).random()


# --- the monitor's formulas -------------------------------------------------------------------


def test_repeat_probability_by_hand_and_by_sampling():
    # sigma = q: D ~ N(0, 2 q^2), s = sqrt(2); erf(1/2) - 2 sqrt(2) (1/sqrt(2 pi) - e^(-1/4)/sqrt(2 pi))
    # = 0.52050 - 2.82843 (0.39894 - 0.31069) = 0.2709.
    assert repeat_probability(1.0, 1.0) == pytest.approx(0.2709, abs=1e-4)
    assert repeat_probability(0.0, 1.0) == 1.0 and repeat_probability(1.0, 0.0) == 0.0
    rng = np.random.default_rng(0)
    for sigma in (0.5, 1.0, 2.0):
        codes = np.round(0.3 + sigma * rng.standard_normal(200_000))
        assert (np.diff(codes) == 0).mean() == pytest.approx(repeat_probability(sigma, 1.0), abs=0.015)


def test_second_difference_variance_of_white_noise():
    assert second_difference_variance(1.0, 0.0) == pytest.approx(6.0)  # 1 + 4 + 1
    assert second_difference_variance(0.0, math.sqrt(12.0)) == pytest.approx(6.0)  # q^2 / 12 a sample
    x = np.random.default_rng(1).standard_normal(100_000) * 0.01
    assert np.mean(np.diff(x, 2) ** 2) == pytest.approx(second_difference_variance(0.01, 0.0), rel=0.02)


def test_motor_residual_follows_what_the_reading_leaves_out():
    """A motor at rest whose sensor reads 0.2 N m over the spring's torque (the command equals
    the spring's): the residual rises as 0.2 (1 - exp(-K t)), 0.1729 N m at t = 0.1 s for
    K = 20 /s (one sample's lag aside)."""
    spring, error = [3.0, 0.0, 0.0, 0.9], [0.0, 0.0, 0.0, 0.2]
    residual = []
    for spring_nm, error_nm, joint in zip(spring, error, LIMITS.joints):
        r, integral = 0.0, 0.0
        for _ in range(100):
            r, integral = motor_residual_step(r, integral, 0.0, 0.0, spring_nm, spring_nm + error_nm, 0.0, 0.0, joint, PARAMS)
        residual.append(r)
    assert residual[3] == pytest.approx(0.2 * (1.0 - math.exp(-2.0)), abs=0.003)
    assert residual[:3] == pytest.approx(np.zeros(3))


def test_the_model_files_motors():
    inertia, damping = motor_inertia_and_damping("tsetserukou")
    np.testing.assert_allclose(inertia, [0.02, 0.02, 0.005, 0.005])  # J_m N^2 of the model file
    np.testing.assert_allclose(damping, [0.5, 0.5, 0.2, 0.2])


def _healthy_readings(seconds, seed=0):
    """A resting arm's readings as the monitor gets them: the gravity torque with the rated
    noise, quantised; the encoders still; the command the gravity torque."""
    rng = np.random.default_rng(seed)
    gravity = MODEL.torque_nm(POSE)
    for k in range(int(seconds / PARAMS.period_s)):
        noisy = gravity + PARAMS.noise_nm * rng.standard_normal(4)
        yield k * PARAMS.period_s, POSE, quantize(noisy, PARAMS.resolution_nm), gravity


def _first_fault(readings, fault=lambda t, torque, angles: (torque, angles)):
    state = initial_state(4, LIMITS)
    for t, angles, torque, command in readings:
        torque, angles = fault(t, np.array(torque), np.array(angles))
        seen = detect_step(state, angles, torque, command, lambda: MODEL.torque_nm(POSE), PARAMS, LIMITS)
        if seen is not None:
            return t, seen
    return None


def test_a_healthy_resting_arm_raises_nothing():
    assert _first_fault(_healthy_readings(3.0)) is None


@pytest.mark.parametrize(
    "kind, fault, within_s",
    [
        ("stuck", lambda t, tau, q: (np.where(np.arange(4) == 3, 0.9, tau) if t >= 0.5 else tau, q), 0.05),
        ("zero", lambda t, tau, q: (np.where(np.arange(4) == 3, 0.0, tau) if t >= 0.5 else tau, q), 0.05),
        ("saturation", lambda t, tau, q: (np.where(np.arange(4) == 3, 4.5, tau) if t >= 0.5 else tau, q), 0.01),
        ("bias_drift", lambda t, tau, q: (tau + np.where(np.arange(4) == 3, max(0.0, t - 0.5), 0.0), q), 0.4),
        ("noise", lambda t, tau, q: (tau + (t >= 0.5) * ELBOW * 10 * PARAMS.noise_nm * np.random.default_rng(int(t * 1e3)).standard_normal(4), q), 0.05),
    ],
)
def test_each_signature_is_named(kind, fault, within_s):
    """Each fault, from 0.5 s on the elbow of a resting arm: its kind, on joint 3, soon after."""
    t, (seen, joint) = _first_fault(_healthy_readings(2.0), fault)
    assert (seen, joint) == (kind, 3)
    assert 0.5 <= t <= 0.5 + within_s


def test_dropped_samples_are_named():
    held = {}

    def drop(t, tau, q):
        if t >= 0.5 and np.random.default_rng(int(t * 1e3)).random() < 0.5:
            tau[3] = held["last"]
        held["last"] = tau[3]
        return tau, q

    t, seen = _first_fault(_healthy_readings(2.0), drop)
    assert seen == ("dropped", 3) and 0.5 < t < 0.8


# --- the injection block, in a small diagram -------------------------------------------------


def _injected(faults, torque_nm, angles_rad, times_s, seed=0):
    """SensorFaults on constant readings (rates 0.1 rad/s): its outputs at `times_s`."""
    builder = DiagramBuilder()
    block = builder.AddSystem(SensorFaults(faults, SENSOR, seed, 0.001))
    for name, value in (("measured_torque_nm", torque_nm), ("motor_angles_rad", angles_rad), ("motor_velocities_rad_per_s", np.full(4, 0.1))):
        source = builder.AddSystem(value if not isinstance(value, np.ndarray) else ConstantVectorSource(value))
        builder.Connect(source.get_output_port(), block.GetInputPort(name))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = block.GetMyContextFromRoot(simulator.get_context())
    out = []
    for t in times_s:
        simulator.AdvanceTo(t)
        out.append({name: block.GetOutputPort(name).Eval(context).copy() for name in ("measured_torque_nm", "motor_angles_rad", "motor_velocities_rad_per_s")})
    return out


def test_the_injection_block_applies_each_fault_from_its_start():
    # The torque ramps at 1 N m/s on every joint, from 0.1 N m.
    ramp = TrajectorySource(PiecewisePolynomial.FirstOrderHold([0.0, 10.0], np.tile([[0.1], [10.1]], 4).T))
    faults = [
        FaultSpec(kind="stuck", joint=0, start_s=0.2),
        FaultSpec(kind="bias_drift", joint=1, start_s=0.1, drift_rate_nm_per_s=2.0),
        FaultSpec(kind="zero", joint=2, start_s=0.3),
        FaultSpec(kind="encoder_stop", joint=3, start_s=0.2),
    ]
    angles = TrajectorySource(PiecewisePolynomial.FirstOrderHold([0.0, 10.0], np.tile([[0.0], [1.0]], 4).T))
    before, after = _injected(faults, ramp, angles, [0.15, 0.5])
    np.testing.assert_allclose(before["measured_torque_nm"], [0.25, 0.25 + 2.0 * 0.05, 0.25, 0.25])
    # Stuck at the last sample before 0.2 s (0.199 s: 0.299 N m); the drift 0.8 N m by 0.5 s.
    np.testing.assert_allclose(after["measured_torque_nm"], [0.299, 0.6 + 0.8, 0.0, 0.6], atol=1e-9)
    np.testing.assert_allclose(after["motor_angles_rad"][:3], [0.05, 0.05, 0.05])
    assert after["motor_angles_rad"][3] == pytest.approx(0.0199)  # held from 0.199 s
    np.testing.assert_allclose(after["motor_velocities_rad_per_s"], [0.1, 0.1, 0.1, 0.0])


def test_saturation_noise_and_drops_are_deterministic():
    torque = np.array([-2.0, 1.0, 0.5, 0.4])
    faults = [
        FaultSpec(kind="saturation", joint=0, start_s=0.1),
        FaultSpec(kind="noise", joint=1, start_s=0.1),
        FaultSpec(kind="dropped", joint=2, start_s=0.1, drop_fraction=1.0),
    ]
    runs = [_injected(faults, ConstantVectorSource(torque), np.zeros(4), [0.05, 0.3], seed) for seed in (0, 0, 1)]
    before, after = runs[0]
    np.testing.assert_allclose(before["measured_torque_nm"], torque)
    assert after["measured_torque_nm"][0] == -FULL_SCALE[0]
    assert after["measured_torque_nm"][1] != torque[1]  # noisier, on the ADC's steps
    assert after["measured_torque_nm"][1] == pytest.approx(quantize(after["measured_torque_nm"][1], SENSOR.resolution_nm()[1]))
    assert after["measured_torque_nm"][2] == torque[2]  # every sample lost: the last one held
    assert after["measured_torque_nm"][1] == runs[1][1]["measured_torque_nm"][1]  # the same seed
    assert after["measured_torque_nm"][1] != runs[2][1]["measured_torque_nm"][1]  # another seed


# --- the monitor, in a small diagram ---------------------------------------------------------


def _monitor_run(offset, seconds=1.5):
    """The monitor on a resting arm: gravity torque plus the rated noise (a RandomSource) plus
    `offset` (a trajectory source), the command the gravity torque. Its outputs at the end."""
    builder = DiagramBuilder()
    monitor = builder.AddSystem(FaultMonitor(MODEL, PARAMS))
    gravity = builder.AddSystem(ConstantVectorSource(MODEL.torque_nm(POSE)))
    noise = builder.AddSystem(RandomSource(RandomDistribution.kGaussian, 4, 0.001))
    scaled = builder.AddSystem(Gain(PARAMS.noise_nm))
    extra = builder.AddSystem(TrajectorySource(offset))
    total = builder.AddSystem(Adder(3, 4))
    builder.Connect(noise.get_output_port(), scaled.get_input_port())
    for i, source in enumerate((gravity.get_output_port(), scaled.get_output_port(), extra.get_output_port())):
        builder.Connect(source, total.get_input_port(i))
    builder.Connect(total.get_output_port(), monitor.GetInputPort("measured_torque_nm"))
    builder.Connect(builder.AddSystem(ConstantVectorSource(POSE)).get_output_port(), monitor.GetInputPort("motor_angles_rad"))
    builder.Connect(gravity.get_output_port(), monitor.GetInputPort("motor_torque_command_nm"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    diagram.SetRandomContext(simulator.get_mutable_context(), RandomGenerator(0))
    simulator.AdvanceTo(seconds)
    context = monitor.GetMyContextFromRoot(simulator.get_context())
    return {name: float(monitor.GetOutputPort(name).Eval(context)[0]) for name in ("fault", "fault_kind", "fault_joint", "fault_time_s")}


def test_the_monitor_on_a_healthy_arm_raises_nothing():
    out = _monitor_run(PiecewisePolynomial(np.zeros(4)))
    assert out == {"fault": 0.0, "fault_kind": 0.0, "fault_joint": -1.0, "fault_time_s": -1.0}


def test_the_monitor_names_a_drift_its_joint_and_when():
    """The shoulder's reading drifts by 1 N m/s from 0.5 s: past the residual's bound (its rated
    non-linearity 0.31 N m, half its friction 0.15 and ten deviations of noise 0.06: 0.525 N m)
    after about 0.58 s of drift with the residual's 50 ms lag."""
    drift = PiecewisePolynomial.FirstOrderHold([0.0, 0.5, 10.0], np.column_stack([np.zeros(4), np.zeros(4), [9.5, 0, 0, 0]]))
    out = _monitor_run(drift)
    assert (out["fault"], fault_name(out["fault_kind"]), out["fault_joint"]) == (1.0, "bias_drift", 0.0)
    assert out["fault_time_s"] == pytest.approx(0.5 + 0.525 + 0.05, abs=0.03)


# --- the scenario's faults: section ----------------------------------------------------------

AVOIDANCE = "task: tactile_avoidance\navoidance: {target_angles_deg: [10, 0, 0, 100]}\n"


def test_the_faults_section_loads_typed():
    scenario = load_scenario_text(AVOIDANCE + "faults:\n  - {kind: bias_drift, joint: 3, start_s: 6.0, drift_rate_nm_per_s: -0.5}\n")
    assert scenario.faults == [FaultSpec(kind="bias_drift", joint=3, start_s=6.0, drift_rate_nm_per_s=-0.5)]
    assert load_scenario_text(AVOIDANCE).faults == []


@pytest.mark.parametrize(
    "fault, message",
    [
        ("{kind: melted, joint: 0, start_s: 1}", "faults[0].kind: unknown fault 'melted'"),
        ("{kind: stuck, joint: 4, start_s: 1}", "faults[0].joint: the arm tsetserukou has joints 0 to 3, got 4"),
        ("{kind: stuck, joint: -1, start_s: 1}", "faults[0].joint"),
        ("{kind: stuck, joint: 0, start_s: -2}", "faults[0].start_s: must be at least one sensor period"),
        ("{kind: bias_drift, joint: 0, start_s: 1, drift_rate_nm_per_s: 0}", "faults[0].drift_rate_nm_per_s"),
        ("{kind: noise, joint: 0, start_s: 1, noise_factor: 0.5}", "faults[0].noise_factor: must be over 1"),
        ("{kind: dropped, joint: 0, start_s: 1, drop_fraction: 1.5}", "faults[0].drop_fraction: must be in (0, 1]"),
        ("{kind: stuck, joint: 0, start_s: 1, when: later}", "faults[0].when: unknown key"),
        ("{kind: stuck, joint: 0.5, start_s: 1}", "faults[0].joint: expected an integer"),
    ],
)
def test_a_bad_fault_is_a_one_line_error(fault, message):
    with pytest.raises(ScenarioError, match=message.replace("[", r"\[").replace("]", r"\]").replace("(", r"\(").replace(")", r"\)")) as error:
        load_scenario_text(AVOIDANCE + f"faults:\n  - {fault}\n")
    assert "\n" not in str(error.value)


def test_faults_only_where_a_monitor_watches():
    with pytest.raises(ScenarioError, match="faults: injected on the tasks press, stiffness_probe, tactile_avoidance"):
        load_scenario_text("arm: wam\ntask: minimum_impedance\nfaults:\n  - {kind: stuck, joint: 0, start_s: 1}\n")


def test_an_encoder_that_stops_while_the_motor_is_commanded_to_move_is_named():
    """The elbow's count stays (as a resting arm's does) while from 0.5 s its command ramps at
    15 N m/s (the probe's 3 deg/s against the 300 N m/rad motor loop), the reading steady: the
    net drive passes what friction holds a still rotor against (0.15 N m, the rated
    non-linearity 0.1125 and eight deviations of noise 0.018: 0.28 N m) after 19 ms, and the
    count has stayed 20 samples by 20 ms."""

    def readings():
        for t, angles, torque, command in _healthy_readings(1.0):
            moving = 15.0 * max(0.0, t - 0.5)
            yield t, angles, torque, command + ELBOW * moving

    t, seen = _first_fault(readings())
    assert seen == ("encoder_stop", 3) and 0.5 + 0.018 < t <= 0.5 + 0.025


def test_a_still_rotor_held_by_friction_raises_nothing_while_its_command_swings():
    """A forearm chattering on a wall: the shoulder's spring torque and the loop's command swing
    together by 1.2 N m at 20 Hz while the rotor, its net drive within the 0.3 N m friction,
    stays on one count. The command changes by four times what turns a free rotor 16 counts;
    the rotor does not turn, and no encoder stop is named."""
    shoulder = np.array([1.0, 0.0, 0.0, 0.0])

    def readings():
        for t, angles, torque, command in _healthy_readings(1.0):
            swing = 0.6 * math.sin(2.0 * math.pi * 20.0 * t)
            held = 0.25 * math.sin(2.0 * math.pi * 7.0 * t)  # within the friction's 0.3 N m
            yield t, angles, quantize(torque + shoulder * swing, PARAMS.resolution_nm), command + shoulder * (swing + held)

    assert _first_fault(readings()) is None


def test_the_drive_friction_holds_a_still_rotor_against():
    """The shoulder: 0.3 N m of friction, 0.3125 of non-linearity, 8 x 0.00625 of noise."""
    assert held_drive_nm(PARAMS)[0] == pytest.approx(0.3 + 0.3125 + 0.05)


def test_an_encoder_that_stops_on_a_turning_motor_is_named():
    """The elbow's motor turns at 0.2 rad/s (6.4 counts a sample), its command what the motor's
    model says that takes; at 0.5 s the count stops and the loop, seeing no motion, ramps its
    command at 60 N m/s. The residual leaves its 0.21 N m bound within a few samples while the
    count has stayed: an encoder stop, not a torque fault."""
    rate = 0.2
    friction = PARAMS.motor_damping_nm_s_per_rad[3] * rate + PARAMS.coulomb_friction_nm[3] * math.tanh(rate / PARAMS.friction_velocity_rad_per_s)

    def readings():
        for t, angles, torque, command in _healthy_readings(1.0):
            turned = quantize(POSE[3] + rate * min(t, 0.5), PARAMS.encoder_resolution_rad)
            yield t, np.where(ELBOW > 0, turned, angles), torque, command + ELBOW * (friction + 60.0 * max(0.0, t - 0.5))

    t, seen = _first_fault(readings())
    assert seen == ("encoder_stop", 3) and 0.5 < t <= 0.5 + 0.02
