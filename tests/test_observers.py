"""The observers' formulas against numbers; the systems are exercised in tests/test_press.py and
tests/test_stiffness_probe.py."""

import numpy as np
import pytest

from tactile_drake.base.filters import low_pass_gain
from tactile_drake.perception.contact_detection import hysteresis_flags, link_angles_from_spring, tare_samples, update_tare
from tactile_drake.perception.gravity_observer import gravity_external_torque_nm
from tactile_drake.perception.momentum_observer import momentum_residual_step


def test_gravity_external_torque_hand_worked():
    # tau_g = 1.0, reading 0.7 with a tare of -0.05: the springs carry 0.75, the push is 0.25
    assert gravity_external_torque_nm(0.7, 1.0, -0.05) == pytest.approx(0.25)


def test_link_angle_behind_the_spring():
    assert link_angles_from_spring(1.0, 10.6, 106.0) == pytest.approx(0.9)


def test_the_tare_averages_the_first_50_ms_at_any_rate():
    assert tare_samples(0.001) == 50 and tare_samples(0.002) == 25 and tare_samples(0.004) == 13
    # The running mean of three offsets, then held.
    tare, count = np.zeros(1), 0
    for offset in (0.3, 0.6, 0.9, 5.0):
        tare, count = update_tare(tare, count, np.array([offset]), samples=3)
    assert count == 3 and tare[0] == pytest.approx(0.6, abs=1e-15)


def test_hysteresis():
    flags = np.array([False, True, True, False])
    values = np.array([0.09, 0.05, 0.03, 0.07])
    np.testing.assert_array_equal(hysteresis_flags(flags, values, 0.08, 0.04), [True, True, False, False])


def test_lowpass_gain_is_the_exact_discretisation():
    assert low_pass_gain(0.001, 0.01) == pytest.approx(1 - np.exp(-0.1))
    assert low_pass_gain(0.001, 0.0) == 1.0


def test_momentum_residual_tracks_a_step_push_on_a_mass():
    """A 1-DOF inertia M = 0.05 kg m^2 at rest, no gravity, pushed from t = 0 by tau_ext = 0.3 Nm
    with the spring torque -0.1 Nm: the residual follows 0.3 (1 - exp(-K t)), K = 40 /s."""
    M, T, K = 0.05, 0.001, 40.0
    v, r, integral = 0.0, np.zeros(1), np.zeros(1)
    for k in range(200):
        v += T * (-0.1 + 0.3) / M
        r, integral = momentum_residual_step(r, integral, np.array([M * v]), np.zeros(1), np.array([-0.1]), np.zeros(1), np.zeros(1), K, T)
    assert r[0] == pytest.approx(0.3 * (1 - np.exp(-K * 0.2)), rel=0.02)


def test_probe_references_hand_worked():
    from tactile_drake.control.probe_controller import constant_velocity_reference, sinusoid_reference

    # The ramp's integral: half the distance of full speed over the ramp, then full speed.
    assert constant_velocity_reference(0.5, 1.0, -0.1, 0.5) == pytest.approx(1.0 - 0.1 * 0.25)
    assert constant_velocity_reference(2.0, 1.0, -0.1, 0.5) == pytest.approx(1.0 - 0.1 * 1.75)
    # Speed just after the ramp is full speed.
    dt = 1e-6
    speed = (constant_velocity_reference(0.5 + dt, 0.0, 0.2, 0.5) - constant_velocity_reference(0.5, 0.0, 0.2, 0.5)) / dt
    assert speed == pytest.approx(0.2, rel=1e-4)
    # The sinusoid after its first period: start + A sin(2 pi t / P).
    assert sinusoid_reference(12.5, 0.3, 0.1, 10.0) == pytest.approx(0.3 + 0.1)


def _step_system_through(system, inputs: list, period_s: float) -> list:
    """Steps a periodic system with each sample's inputs (port name -> value) held over its
    sample; returns every output port's value after each sample's update (name -> value)."""
    from pydrake.systems.analysis import Simulator

    simulator = Simulator(system)
    context = simulator.get_mutable_context()
    simulator.Initialize()
    names = [system.get_output_port(i).get_name() for i in range(system.num_output_ports())]
    outputs = []
    for k, values in enumerate(inputs):
        for name, value in values.items():
            system.GetInputPort(name).FixValue(context, value)
        simulator.AdvanceTo((k + 0.5) * period_s)
        outputs.append({name: system.GetOutputPort(name).Eval(context).copy() for name in names})
    return outputs


def test_the_gravity_observer_s_c_plus_plus_update_gives_its_plain_step():
    """The GravityObserver (a discrete SymbolicVectorSystem) against `gravity_observer_step` with
    the model's own gravity torque, sample by sample over 200 samples: the arm resting while the
    tare averages (50 samples), a push that raises and drops joints' flags, and a torque jump that
    flags an impact; every output within 1e-12, every flag equal."""
    from tactile_drake.perception.arm_model import ArmModel
    from tactile_drake.perception.gravity_observer import TSETSERUKOU_DETECTION, GravityObserver, gravity_observer_step

    model = ArmModel("tsetserukou", mass_scale=1.05, com_offset_m=0.003)
    T, n, k_s = 0.001, model.arm.num_joints, model.arm.params.spring_stiffness_nm_per_rad
    observer = GravityObserver(model, TSETSERUKOU_DETECTION, T)
    rng = np.random.default_rng(4)
    link = np.array([0.2, -0.1, 0.4, 1.0])
    inputs = []
    for k in range(200):
        push = np.array([0.0, 0.15, 0.05, 0.03]) * (70 <= k < 130) + np.array([1.5, 0.0, 0.0, 0.0]) * (k == 160)
        torque = model.torque_nm(link) - push + 0.002 * rng.standard_normal(n)
        inputs.append({"motor_angles_rad": link + torque / k_s + 1e-5 * rng.standard_normal(n), "measured_torque_nm": torque})
        link = link + 2e-4
    got = _step_system_through(observer, inputs, T)
    x = dict(external=np.zeros(n), flags=np.zeros(n), rate=np.zeros(n), previous=np.zeros(n), tare=np.zeros(n), tare_count=0, gravity=np.zeros(n), link=np.zeros(n), impact=0.0, contact=0.0)
    names = {"external_torque_nm": "external", "contact_flags": "flags", "contact": "contact", "torque_rate_nm_per_s": "rate", "impact": "impact", "model_gravity_torque_nm": "gravity", "link_angles_rad": "link"}
    seen_flags, seen_impact = 0, 0
    for values, out in zip(inputs, got):
        x = gravity_observer_step(x, values["motor_angles_rad"], values["measured_torque_nm"], model.torque_nm, k_s, TSETSERUKOU_DETECTION, tare_samples(T), low_pass_gain(T, TSETSERUKOU_DETECTION.rate_time_constant_s), T)
        for port, block in names.items():
            np.testing.assert_allclose(out[port], np.atleast_1d(x[block]), rtol=0, atol=1e-12, err_msg=port)
        seen_flags += int(x["flags"].sum())
        seen_impact += int(x["impact"])
    assert seen_flags > 50 and 0 < seen_impact < 30  # the push flagged joints, the jump an impact
    assert x["tare_count"] == 50 and not x["flags"].any()
