"""The torque sensor's reading model against hand-worked numbers and statistics."""

import numpy as np
import pytest
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from tactile_drake.arms.tsetserukou import TSETSERUKOU_JOINTS
from tactile_drake.hardware.sensor_model import (
    TorqueSensorModel,
    calibrate_from_weights,
    nonlinearity_nm,
    quantize,
    sensor_reading_nm,
    weights_on_lever_calibration,
)

FS = TSETSERUKOU_JOINTS.sensor_full_scale_nm


def test_nonlinearity_hand_worked():
    # FS 4.5 Nm, 2.5 %: A = 3.5 * 0.1125 = 0.39375; at tau = FS: A (1 - 5/7) = 0.1125 Nm.
    assert nonlinearity_nm(4.5, 4.5, 0.025) == pytest.approx(0.1125)
    assert nonlinearity_nm(-4.5, 4.5, 0.025) == pytest.approx(-0.1125)
    # at x = 0.5: A (1/32 - 5/56) = 0.39375 * -0.058036 = -0.022852 Nm
    assert nonlinearity_nm(2.25, 4.5, 0.025) == pytest.approx(-0.022852, abs=1e-6)
    # flat at zero load
    assert nonlinearity_nm(0.01, 4.5, 0.025) == pytest.approx(0.0, abs=1e-7)


def test_nonlinearity_is_a_deviation_from_the_identity_best_fit_line():
    tau = np.linspace(-4.5, 4.5, 2001)
    reading = tau + nonlinearity_nm(tau, 4.5, 0.025)
    gain, offset = np.polyfit(tau, reading, 1)
    assert gain == pytest.approx(1.0, abs=2e-3)
    assert offset == pytest.approx(0.0, abs=1e-9)
    assert np.max(np.abs(reading - tau)) / 4.5 == pytest.approx(0.025, rel=1e-6)


def test_quantize_and_saturate():
    model = TorqueSensorModel(full_scale_nm=FS, nonlinearity_fraction=0.0, noise_fraction=0.0)
    # 12 bits over [-4.5, 4.5]: 9 / 4096 = 2.197e-3 Nm per count.
    assert model.resolution_nm()[3] == pytest.approx(9.0 / 4096)
    assert quantize(0.0033, 9.0 / 4096) == pytest.approx(2 * 9.0 / 4096)
    reading = sensor_reading_nm(model, np.array([20.0, -20.0, 1.0, -9.0]), np.zeros(4))
    np.testing.assert_allclose(reading[[0, 1, 3]], [12.5, -10.5, -4.5], atol=0.004)
    unsaturated = TorqueSensorModel(full_scale_nm=FS, nonlinearity_fraction=0.0, noise_fraction=0.0, saturate=False)
    assert sensor_reading_nm(unsaturated, np.array([0, 0, 0, 9.0]), np.zeros(4))[3] == pytest.approx(9.0, abs=2e-3)


def test_noise_statistics():
    model = TorqueSensorModel(full_scale_nm=FS, nonlinearity_fraction=0.0, noise_fraction=0.002, quantization_bits=16)
    rng = np.random.default_rng(3)
    samples = np.array([sensor_reading_nm(model, np.full(4, 1.0), rng.standard_normal(4)) for _ in range(20000)])
    np.testing.assert_allclose(samples.std(axis=0), 0.002 * FS, rtol=0.03)
    standard_error = 0.002 * FS / np.sqrt(20000)
    assert np.all(np.abs(samples.mean(axis=0) - 1.0) < 4 * standard_error + 1e-4)


def test_fit_of_known_line():
    cal = calibrate_from_weights([0, 1, 2, 3], [0.5, 2.5, 4.5, 6.5], 10.0)
    assert (cal.gain, cal.offset_nm, cal.nonlinearity_fraction_of_full_scale) == pytest.approx((2.0, 0.5, 0.0), abs=1e-12)


@pytest.mark.parametrize("joint", [0, 3])
def test_weights_calibration_recovers_the_seed_nonlinearity(joint):
    model = TorqueSensorModel(full_scale_nm=FS)
    cal = weights_on_lever_calibration(model, joint, samples_per_weight=100)
    assert cal.gain == pytest.approx(1.0, abs=0.01)
    assert cal.offset_nm == pytest.approx(0.0, abs=0.002 * FS[joint])
    assert cal.nonlinearity_fraction_of_full_scale == pytest.approx(0.025, abs=0.002)


def test_spring_force_matrix_is_the_spring_torque_on_both_sides():
    """G x puts +tau_s on each link and -tau_s on its motor, tau_s = k_s (q_m - q_l) + d_s (v_m - v_l)."""
    from pydrake.multibody.plant import MultibodyPlant

    from tactile_drake.arms.elastic import elastic_arm
    from tactile_drake.arms.parse import add_arm
    from tactile_drake.hardware.torque_sensor import spring_force_matrix, spring_torque_nm

    plant = MultibodyPlant(0.0)
    instance = add_arm(plant)
    plant.Finalize()
    arm = elastic_arm(plant, instance)
    x = np.random.default_rng(3).standard_normal(arm.num_positions + arm.num_velocities)
    force = spring_force_matrix(arm) @ x
    tau = spring_torque_nm(arm, x)
    np.testing.assert_allclose(force[arm.link_v], tau, rtol=1e-12)
    np.testing.assert_allclose(force[arm.motor_v], -tau, rtol=1e-12)
    # by hand at the elbow: k = 106 Nm/rad, d = 0.05 Nm s/rad
    q, v = x[: arm.num_positions], x[arm.num_positions :]
    elbow = 106.0 * (q[arm.motor_q[3]] - q[arm.link_q[3]]) + 0.05 * (v[arm.motor_v[3]] - v[arm.link_v[3]])
    assert force[arm.link_v[3]] == pytest.approx(elbow, rel=1e-12)


@pytest.mark.parametrize("joint", [0, 3])
def test_the_bench_calibration_curve_takes_out_the_non_linearity(joint):
    """The seed's weights on a lever (81 loads, 200 noisy 12-bit readings each), fitted as a
    degree-7 curve of load against reading: applied to noise-free readings across the range it
    gives back the load within 0.02 % of full scale, where the reading alone deviates by up to
    2.5 %; the C++ system that applies it gives the same numbers."""
    from tactile_drake.hardware.sensor_model import calibration_curve
    from tactile_drake.perception.torque_linearizer import torque_linearizer

    model = TorqueSensorModel(full_scale_nm=np.array([12.5, 10.5, 4.5, 4.5]))
    exact = TorqueSensorModel(full_scale_nm=model.full_scale_nm, noise_fraction=0.0, quantization_bits=0)
    fs = model.full_scale_nm[joint]
    loads = np.linspace(-fs, fs, 201)
    torque = np.zeros((len(loads), 4))
    torque[:, joint] = loads
    readings = sensor_reading_nm(exact, torque, np.zeros(torque.shape))[:, joint]
    assert np.max(np.abs(readings - loads)) == pytest.approx(0.025 * fs, rel=1e-6)
    curve = calibration_curve(model, joint)
    calibrated = fs * np.polyval(curve, readings / fs)
    assert np.max(np.abs(calibrated - loads)) < 2e-4 * fs
    curves = [calibration_curve(model, j) for j in range(4)]
    system = torque_linearizer(model.full_scale_nm, curves)
    context = system.CreateDefaultContext()
    reading = np.zeros(4)
    reading[joint] = readings[150]
    system.get_input_port().FixValue(context, reading)
    assert system.get_output_port().Eval(context)[joint] == pytest.approx(calibrated[150], abs=1e-12)


def _elastic_arm():
    from pydrake.multibody.plant import MultibodyPlant

    from tactile_drake.arms.elastic import elastic_arm
    from tactile_drake.arms.parse import add_arm

    plant = MultibodyPlant(0.0)
    instance = add_arm(plant)
    plant.Finalize()
    return plant, elastic_arm(plant, instance)


def _sensor_cases(arm, model, rng):
    """(plant states, noise samples): random states and noise; loads at and about the rails
    (+/- FS, by the springs' deflection at rest); and, with quantisation, pre-quantisation values
    a hair from the midpoints between codes and from the codes themselves."""
    from tactile_drake.hardware.sensor_model import nonlinearity_nm
    from tactile_drake.hardware.torque_sensor import spring_torque_nm

    nx, n = arm.num_positions + arm.num_velocities, arm.num_joints
    fs, k = model.full_scale_nm, arm.params.spring_stiffness_nm_per_rad
    states = [rng.standard_normal(nx) * scale for scale in (1e-3, 1e-2, 0.1, 1.0) for _ in range(200)]
    for factor in (1.0, -1.0, 1.0 - 1e-9, -1.0 + 1e-9, 1.0 + 1e-9, 1.02, -1.5, 0.999, 3.0):
        x = np.zeros(nx)
        x[arm.motor_q] = factor * fs / k
        states.append(x)
    noises = [rng.standard_normal(n) for _ in states]
    resolution = model.resolution_nm()
    if (resolution > 0).all():
        for offset in (0.5, 0.5 - 1e-9, 0.5 + 1e-9, 0.5 - 1e-6, 1e-9, -1e-9):
            for x in states[:200:10]:
                load = np.clip(spring_torque_nm(arm, x), -fs, fs) if model.saturate else spring_torque_nm(arm, x)
                clean = load + nonlinearity_nm(load, fs, model.nonlinearity_fraction)
                target = (np.round(clean / resolution) + offset) * resolution
                states.append(x)
                noises.append((target - clean) / (model.noise_fraction * fs))
    return states, noises


@pytest.mark.parametrize(
    "options",
    [{}, {"quantization_bits": 0}, {"saturate": False}, {"quantization_bits": 16, "nonlinearity_fraction": 0.0}],
    ids=["shipped", "unquantised", "unsaturated", "16_bit_linear"],
)
def test_the_torque_sensor_s_drake_systems_give_the_plain_math(options):
    """The torque_sensor Diagram (MatrixGains and a SymbolicVectorSystem, evaluated in C++)
    against `spring_torque_nm` and `sensor_reading_nm` on the same states and noise samples: the
    spring torque and the reading within 1e-12 N m, and the same ADC code for every reading,
    at the rails and a hair from a code's edge too."""
    from tactile_drake.hardware.torque_sensor import spring_torque_nm, torque_sensor

    _, arm = _elastic_arm()
    model = TorqueSensorModel(full_scale_nm=arm.params.sensor_full_scale_nm, **options)
    sensor = torque_sensor(arm, model)
    assert sensor.get_name() == "torque_sensor"
    assert [sensor.get_input_port(i).get_name() for i in range(sensor.num_input_ports())] == ["plant_state", "noise"]
    assert [sensor.get_output_port(i).get_name() for i in range(sensor.num_output_ports())] == ["measured_torque_nm", "spring_torque_nm"]
    context = sensor.CreateDefaultContext()
    resolution = model.resolution_nm()
    states, noises = _sensor_cases(arm, model, np.random.default_rng(7))
    for x, noise in zip(states, noises):
        sensor.GetInputPort("plant_state").FixValue(context, x)
        sensor.GetInputPort("noise").FixValue(context, noise)
        spring = spring_torque_nm(arm, x)
        expected = sensor_reading_nm(model, spring, noise)
        reading = sensor.GetOutputPort("measured_torque_nm").Eval(context)
        np.testing.assert_allclose(sensor.GetOutputPort("spring_torque_nm").Eval(context), spring, rtol=0, atol=1e-12)
        np.testing.assert_allclose(reading, expected, rtol=0, atol=1e-12)
        if (resolution > 0).all():
            np.testing.assert_array_equal(np.round(reading / resolution), np.round(expected / resolution))


class _Reader(LeafSystem):
    """Keeps, at each of its periodic discrete updates, the value its input has then: what an
    observer reads."""

    def __init__(self, size: int, period_s: float):
        super().__init__()
        self.samples = []
        self._input = self.DeclareVectorInputPort("u", size)
        self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._read)

    def _read(self, context, discrete_state):
        self.samples.append((context.get_time(), self._input.Eval(context).copy()))


@pytest.mark.parametrize("case", ["shipped", "with_a_fault", "plant_stepped_in_discrete_updates"])
def test_the_logged_reading_is_the_one_the_observers_read(case):
    """The log's torque reading at t_k+1 is the one that the discrete updates at t_k read (an
    observer stand-in keeps what it reads), in the shipped configuration (the plant steps in the
    unrestricted updates: the logger is given the reading the observers computed), with a fault
    whose reading moves with the time (a per-sample noise) and with the plant stepping in the
    discrete updates (both through the station's hold). The arm, commanded nothing, sags on its
    springs, so every sample differs."""
    from pydrake.common import RandomGenerator
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.primitives import ConstantVectorSource

    from tactile_drake.base.paths import examples_dir
    from tactile_drake.core.scenario import FaultSpec
    from tactile_drake.core.station import log_common, start_elastic_task
    from tactile_drake.tasks.scenario_file import load_scenario

    scenario = load_scenario(examples_dir() / "scenarios" / "press_sponge.yaml")
    if case == "with_a_fault":
        scenario.faults = [FaultSpec(kind="noise", joint=3, start_s=0.005, noise_factor=20.0)]
    if case == "plant_stepped_in_discrete_updates":
        scenario = scenario.with_plant_config(use_sampled_output_ports=False)
    start = start_elastic_task(scenario)
    builder, parts, period = start.builder, start.parts, scenario.sensor.period_s
    n = parts.arm.num_joints
    command = builder.AddNamedSystem("no_command", ConstantVectorSource(np.zeros(n)))
    builder.Connect(command.get_output_port(), parts.drive.GetInputPort("motor_torque_command_nm"))
    reader = builder.AddNamedSystem("reader", _Reader(n, period))
    builder.Connect(parts.readings.measured_torque_nm, reader.GetInputPort("u"))
    loggers = log_common(builder, period, parts, start.gravity_observer, start.momentum_observer)
    # The reading port logged as it is, for comparison: where the station holds it, this is not
    # what the observers read, so the check below can fail.
    direct = LogVectorOutput(parts.readings.measured_torque_nm, builder, period)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    diagram.SetRandomContext(context, RandomGenerator(5))
    simulator.AdvanceTo(0.03)
    log = loggers["measured_torque_nm"].FindLog(context)
    times, read = zip(*reader.samples)
    np.testing.assert_allclose(log.sample_times()[1:], np.array(times) + period, rtol=0, atol=1e-12)
    logged = log.data().T[1:]
    np.testing.assert_array_equal(logged, np.array(read))
    assert len({tuple(row) for row in logged}) == len(logged)
    assert np.array_equal(direct.FindLog(context).data().T[1:], logged) == (case == "shipped")


def test_the_direct_drive_encoders_c_plus_plus_readings_are_quantize_s():
    """joint_encoders (a SymbolicVectorSystem) against `quantize` of the plant's joint angles and
    rates, bit for bit: random states, values on exact half-steps (numpy rounds ties to even),
    and a rate resolution of 0 (the rates as they are)."""
    from pydrake.multibody.plant import MultibodyPlant

    from tactile_drake.arms.parse import add_arm
    from tactile_drake.arms.rigid import rigid_arm
    from tactile_drake.hardware.direct_drive_encoders import joint_encoders

    plant = MultibodyPlant(0.0)
    instance = add_arm(plant, "planar3")
    plant.Finalize()
    arm = rigid_arm(plant, instance)
    nq, angle_res, rate_res = arm.num_positions, 2 * np.pi / 2**19, 1e-3
    rng = np.random.default_rng(3)
    for resolution in (rate_res, 0.0):
        encoders = joint_encoders(arm, angle_res, resolution)
        context = encoders.CreateDefaultContext()
        for k in range(100):
            x = rng.standard_normal(nq + arm.num_velocities)
            if k % 4 == 0:  # ties
                x[:nq] = (np.round(x[:nq] / angle_res) + 0.5) * angle_res
                x[nq:] = (np.round(x[nq:] / rate_res) + 0.5) * rate_res
            encoders.GetInputPort("plant_state").FixValue(context, x)
            np.testing.assert_array_equal(encoders.GetOutputPort("joint_angles_rad").Eval(context), quantize(x[:nq][arm.q], angle_res))
            np.testing.assert_array_equal(encoders.GetOutputPort("joint_velocities_rad_per_s").Eval(context), quantize(x[nq:][arm.v], resolution))


def _encoder_samples(encoders, states, num_positions, period_s):
    """Each output of `encoders` at t = 0 before any sample (their start set to the first state's
    positions), then after each sample of `states`."""
    from test_observers import _step_system_through

    encoders.set_start_positions(states[0][:num_positions])
    context = encoders.CreateDefaultContext()
    encoders.GetInputPort("plant_state").FixValue(context, states[0])
    first = {encoders.get_output_port(i).get_name(): encoders.get_output_port(i).Eval(context).copy() for i in range(encoders.num_output_ports())}
    return first, _step_system_through(encoders, [{"plant_state": x} for x in states], period_s)


def test_the_elastic_arm_s_c_plus_plus_encoders_sample_and_difference_as_quantize_does():
    """elastic_joint_encoders against `quantize` and the backward difference: at t = 0, before
    any sample, the reading of the start positions and a rate of 0; after each sample, that
    sample's reading and (reading - the one before) / T (the one before the first: the start's),
    to 1e-12."""
    from pydrake.multibody.plant import MultibodyPlant

    from tactile_drake.arms.elastic import elastic_arm
    from tactile_drake.arms.parse import add_arm
    from tactile_drake.hardware.elastic_joint_encoders import elastic_joint_encoders

    plant = MultibodyPlant(0.0)
    instance = add_arm(plant)
    plant.Finalize()
    arm = elastic_arm(plant, instance)
    T, nq = 0.001, arm.num_positions
    rng = np.random.default_rng(8)
    q0 = rng.standard_normal(nq + arm.num_velocities)
    states = [q0 + 1e-3 * k * rng.standard_normal(len(q0)) for k in range(30)]
    first, after = _encoder_samples(elastic_joint_encoders(arm, T), states, nq, T)
    resolution = arm.params.motor_encoder_resolution_rad
    readings = [quantize(x[:nq][arm.motor_q], resolution) for x in states]
    np.testing.assert_array_equal(first["motor_angles_rad"], readings[0])
    assert not first["motor_velocities_rad_per_s"].any()
    for k, out in enumerate(after):
        np.testing.assert_array_equal(out["motor_angles_rad"], readings[k])
        rate = (readings[k] - readings[k - 1]) / T if k else np.zeros(arm.num_joints)
        np.testing.assert_allclose(out["motor_velocities_rad_per_s"], rate, rtol=0, atol=1e-12)
    assert np.abs(after[-1]["motor_velocities_rad_per_s"]).max() > 0.1  # the rates moved

