"""Seed 001 on the WAM: the closed-form model against Drake, the friction law, the plant's
stiction, the control law's algebra, identification, and the experiments end to end."""

import copy

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import MultibodyForces, RevoluteJoint, SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from tactile_drake.arms.parse import add_arm
from tactile_drake.arms.wam import COULOMB_FRICTION_NM, VISCOUS_FRICTION_NM_S_PER_RAD
from tactile_drake.control.minimum_impedance_law import NO_FRICTION, FrictionModel, ImpedanceGains, inverse_kinematics_rad, law_gains, minimum_impedance_torque_nm
from tactile_drake.control.wam_dynamics import WamGeometry, WamModel, regressor, tip_bias_acceleration, tip_jacobian, tip_position_m, true_base_parameters
from tactile_drake.control.wam_trajectories import Probing, Quadrant
from tactile_drake.core.scenario import ScenarioError
from tactile_drake.tasks.scenario_file import load_scenario, load_scenario_text
from tactile_drake.hardware.friction import friction_torque_nm
from tactile_drake.hardware.joint_stiction import JointStiction
from tactile_drake.identification.regression import coulomb_from_ramps, least_squares, stacked_regression
from tactile_drake.runs.runner import run

from conftest import ROOT, full_tier_except

SCENARIOS = ROOT / "examples" / "scenarios"
ACTIVE = [0, 1, 3]


@pytest.fixture(scope="module")
def wam_plant():
    plant = MultibodyPlant(0.0)
    instance = add_arm(plant, "wam")
    plant.Finalize()
    return plant, plant.CreateDefaultContext(), instance


def drake_torque(plant, context, q3, v3, a3):
    """Drake's inverse dynamics (damping included) of the three controlled joints, roll at 0."""
    q, v, a = np.zeros(4), np.zeros(4), np.zeros(4)
    q[ACTIVE], v[ACTIVE], a[ACTIVE] = q3, v3, a3
    plant.SetPositions(context, q)
    plant.SetVelocities(context, v)
    forces = MultibodyForces(plant)
    plant.CalcForceElementsContribution(context, forces)
    return plant.CalcInverseDynamics(context, a, forces)[ACTIVE]


def test_regressor_and_kinematics_match_drake(wam_plant):
    from pydrake.multibody.tree import JacobianWrtVariable

    plant, context, instance = wam_plant
    beta = true_base_parameters(plant, context, instance)
    model = WamModel(beta)
    frame = plant.GetBodyByName("wam_forearm", instance).body_frame()
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, v, a = rng.normal(size=(3, 3))
        lam, known = regressor(q, v, a)
        np.testing.assert_allclose(lam @ beta + known, drake_torque(plant, context, q, v, a), atol=1e-10)
        np.testing.assert_allclose(model.mass_matrix(q), plant.CalcMassMatrix(context)[np.ix_(ACTIVE, ACTIVE)], atol=1e-12)
        H, Cqd, G = model.terms(q, v)
        np.testing.assert_allclose(H @ a + Cqd + G + beta[7:] * v, drake_torque(plant, context, q, v, a), atol=1e-10)
        world = plant.world_frame()
        J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, frame, [0.35, 0, 0], world, world)
        np.testing.assert_allclose(tip_jacobian(q), J[:, ACTIVE], atol=1e-12)
        bias = plant.CalcBiasTranslationalAcceleration(context, JacobianWrtVariable.kV, frame, [0.35, 0, 0], world, world)[:, 0]
        np.testing.assert_allclose(tip_bias_acceleration(q, v), bias, atol=1e-12)
        np.testing.assert_allclose(tip_position_m(q), plant.CalcPointsPositions(context, frame, [0.35, 0, 0], world)[:, 0], atol=1e-12)


def _set_about_origin(plant, context, body, mass, first_moment, inertia_about_origin):
    body.SetSpatialInertiaInBodyFrame(
        context, SpatialInertia(mass, first_moment / mass, UnitInertia(*np.diag(inertia_about_origin) / mass, 0, 0, 0))
    )


def test_the_seeds_twelve_parameters_have_rank_ten(wam_plant):
    """Columns of the seed's Psi by perturbing Drake's bodies (not by our regressor): rank 10,
    col(I_z1) = col(I_x2) + col(I_y2 + m2 r2^2) = col(I_x3) + col(I_y3 + m3 r3^2)."""
    plant, context, instance = wam_plant
    bodies = {name: plant.GetBodyByName(name, instance) for name in ("wam_link1", "wam_upper_arm", "wam_forearm")}
    nominal = {}
    for name, body in bodies.items():
        M = body.CalcSpatialInertiaInBodyFrame(context)
        nominal[name] = (M.get_mass(), M.get_mass() * M.get_com(), M.CalcRotationalInertia().CopyToFullMatrix3())
    # (body, what): "I" + axis index about the origin, or "mr" (first moment along x).
    psi = [("wam_link1", 2), ("wam_upper_arm", 0), ("wam_upper_arm", 2), ("wam_upper_arm", 1), ("wam_upper_arm", "mr"),
           ("wam_forearm", "mr"), ("wam_forearm", 0), ("wam_forearm", 1), ("wam_forearm", 2)]
    rng = np.random.default_rng(5)
    states = rng.normal(size=(12, 3, 3))

    def torques():
        return np.concatenate([drake_torque(plant, context, *state) for state in states])

    base = torques()
    columns = []
    eps = 1e-3
    for name, what in psi:
        m, h, I = nominal[name]
        h2, I2 = h.copy(), I.copy()
        if what == "mr":
            h2[0] += eps
        else:
            I2[what, what] += eps
        _set_about_origin(plant, context, bodies[name], m, h2, I2)
        columns.append((torques() - base) / eps)
        _set_about_origin(plant, context, bodies[name], m, h, I)
    columns += [np.concatenate([np.diag(state[1])[j] for state in states]) for j in range(3)]  # V_i qd_i
    Lambda = np.column_stack(columns)
    assert np.linalg.matrix_rank(Lambda, tol=1e-8 * np.abs(Lambda).max()) == 10
    np.testing.assert_allclose(Lambda[:, 0], Lambda[:, 1] + Lambda[:, 3], atol=1e-6)
    np.testing.assert_allclose(Lambda[:, 0], Lambda[:, 6] + Lambda[:, 7], atol=1e-6)


def test_friction_band_is_continuous_hand_worked():
    V, S, d = np.array([1.0]), np.array([1.0]), 0.02
    # Inside the band: V qd + (S/d)(2 qd - qd^2/d) = 0.01 + 50 (0.02 - 0.005) = 0.76.
    assert friction_torque_nm([0.01], V, S, d)[0] == pytest.approx(0.76)
    assert friction_torque_nm([-0.01], V, S, d)[0] == pytest.approx(-0.76)
    # At the band's edge both branches give V d + S; the printed sign would give V d + 3 S.
    inside, outside = friction_torque_nm([d * (1 - 1e-9)], V, S, d)[0], friction_torque_nm([d * (1 + 1e-9)], V, S, d)[0]
    assert inside == pytest.approx(outside, abs=1e-6) == pytest.approx(1.02, abs=1e-6)
    assert friction_torque_nm([0.5], V, S, d)[0] == pytest.approx(1.5)


def _rotor_under_torque(torque_nm: float, coulomb_nm: float = 0.5, duration_s: float = 3.0):
    """A rotor (0.1 kg m^2, vertical axis, viscous 1 N m s/rad) with stiction, a constant torque."""
    plant = MultibodyPlant(0.001)
    body = plant.AddRigidBody("rotor", SpatialInertia.SolidCylinderWithMass(12.0, 0.129, 0.05, [0, 0, 1]))
    joint = plant.AddJoint(RevoluteJoint("spin", plant.world_frame(), body.body_frame(), [0, 0, 1], 1.0))
    plant.AddJointActuator("spin", joint)
    plant.Finalize()
    builder = DiagramBuilder()
    builder.AddSystem(plant)
    stiction = builder.AddSystem(JointStiction(1, [0], [coulomb_nm], 0.001, 1000.0, 5.0, 1))
    builder.Connect(plant.get_state_output_port(), stiction.GetInputPort("plant_state"))
    builder.Connect(stiction.GetOutputPort("generalized_force_nm"), plant.get_applied_generalized_force_input_port())
    source = builder.AddSystem(ConstantVectorSource([torque_nm]))
    builder.Connect(source.get_output_port(), plant.get_actuation_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    angles = []
    for t in np.arange(0.1, duration_s + 1e-9, 0.1):
        simulator.AdvanceTo(t)
        angles.append(plant.GetPositions(plant.GetMyContextFromRoot(simulator.get_context()))[0])
    state = plant.GetPositionsAndVelocities(plant.GetMyContextFromRoot(simulator.get_context()))
    return np.array(angles), state[1]


def test_stiction_holds_below_coulomb_without_creep_and_slides_above():
    angles, rate = _rotor_under_torque(0.45)  # 0.9 S, applied at once
    # The step overshoots the bristles' give S / k (to 1.8 S on the spring), slips a little and
    # then holds: within twice the give, and still.
    assert np.abs(angles).max() <= 2.0 * 0.5 / 1000.0
    assert abs(angles[-1] - angles[len(angles) // 2]) < 1e-7  # no creep over the last 1.5 s
    assert abs(rate) < 1e-6  # and no ringing
    angles, rate = _rotor_under_torque(0.55)  # 1.1 S: slides at (0.55 - 0.5) / V = 0.05 rad/s
    assert rate == pytest.approx(0.05, rel=0.02)


def test_the_law_gives_the_arm_the_impedance_it_asks():
    """The algebra alone, with friction off on both sides: with the exact model, the tip's
    acceleration under eq. 3.6 is Xdd_o + Lambda^-1 (K e + B ed), Lambda = J^-T H J^-1 (no
    contact). The friction against the plant's own law is the next test."""
    plant = MultibodyPlant(0.0)
    instance = add_arm(plant, "wam")
    plant.Finalize()
    beta = true_base_parameters(plant, plant.CreateDefaultContext(), instance)
    model, friction = WamModel(beta), FrictionModel(beta[7:], np.array([1.0, 1.5, 0.6]))
    gains = ImpedanceGains(stiffness_n_per_m=50.0, damping_n_s_per_m=5.0, friction_source=NO_FRICTION)
    q, qd = np.array([0.3, 0.2, -1.1]), np.array([0.2, -0.4, 0.5])
    X_o, Xd_o, Xdd_o = tip_position_m(q) + [0.01, -0.02, 0.005], np.array([0.1, 0.0, -0.05]), np.array([0.3, 0.2, -0.1])
    tau = minimum_impedance_torque_nm(model, friction, gains, q, qd, X_o, Xd_o, Xdd_o)
    J, H = tip_jacobian(q), model.mass_matrix(q)
    qdd = np.linalg.solve(H, tau - model.coriolis_nm(q, qd) - model.gravity_nm(q))
    Lambda = np.linalg.inv(J @ np.linalg.solve(H, J.T))
    e, ed = X_o - tip_position_m(q), Xd_o - J @ qd
    expected = Xdd_o + np.linalg.solve(Lambda, 50.0 * e + 5.0 * ed)
    np.testing.assert_allclose(J @ qdd + tip_bias_acceleration(q, qd), expected, atol=1e-10)


def _plant_tip_acceleration(wam_plant, q, qd, tau):
    """The tip's acceleration under joint torques `tau` as the plant has it: its own inertia,
    gravity, Coriolis and joint damping (Drake's inverse dynamics, solved for the acceleration)
    and its own stick-slip friction (`JointStiction`, its bristles slipped in the direction of
    motion, as they are once a joint slides)."""
    plant, context, _ = wam_plant
    bias = drake_torque(plant, context, q, qd, np.zeros(3))
    H = np.column_stack([drake_torque(plant, context, q, qd, column) - bias for column in np.eye(3)])
    k = 1000.0
    stiction = JointStiction(4, ACTIVE, COULOMB_FRICTION_NM, 0.001, k, 5.0)
    stiction_context = stiction.CreateDefaultContext()
    state = np.zeros(8)
    state[ACTIVE], state[4 + np.array(ACTIVE)] = q, qd
    stiction.GetInputPort("plant_state").FixValue(stiction_context, state)
    stiction_context.SetDiscreteState(np.sign(qd) * COULOMB_FRICTION_NM / k)
    friction = stiction.GetOutputPort("generalized_force_nm").Eval(stiction_context)[ACTIVE]
    qdd = np.linalg.solve(H, tau + friction - bias)
    return tip_jacobian(q) @ qdd + tip_bias_acceleration(q, qd), H


@pytest.mark.parametrize("law", ["printed", "corrected"])
def test_the_law_against_the_plants_own_friction(wam_plant, law):
    """Every joint sliding (beyond the friction band), the plant's friction is its joints'
    damping V qd and its bristles' Coulomb level S sign(qd). The printed law feeds D(qd) forward
    on the measured rates, which is that friction: the tip's acceleration is eq. 3.3's impedance,
    Lambda^-1 (K e + B ed), from the plant's own mass matrix. The corrected law feeds it forward
    on the desired rates J^-1 Xd_o (and Xdd_o): its acceleration is off by
    J H^-1 (D(qd_d) - D(qd)), which this measures (the desired rates here are not the arm's)."""
    plant, context, instance = wam_plant
    beta = true_base_parameters(plant, context, instance)
    model, friction = WamModel(beta), FrictionModel(VISCOUS_FRICTION_NM_S_PER_RAD, COULOMB_FRICTION_NM)
    gains = law_gains(law, 50.0, 5.0)
    q, qd = np.array([0.3, 0.2, -1.1]), np.array([0.2, -0.4, 0.5])
    X_o, Xd_o, Xdd_o = tip_position_m(q) + [0.01, -0.02, 0.005], np.array([0.1, 0.0, -0.05]), np.array([0.3, 0.2, -0.1])
    tau = minimum_impedance_torque_nm(model, friction, gains, q, qd, X_o, Xd_o, Xdd_o)
    accel, H = _plant_tip_acceleration(wam_plant, q, qd, tau)
    J = tip_jacobian(q)
    Lambda = np.linalg.inv(J @ np.linalg.solve(H, J.T))
    asked = np.linalg.solve(Lambda, 50.0 * (X_o - tip_position_m(q)) + 5.0 * (Xd_o - J @ qd))
    if law == "printed":
        np.testing.assert_allclose(accel, asked, atol=1e-8)
    else:
        D = lambda rates: friction_torque_nm(rates, VISCOUS_FRICTION_NM_S_PER_RAD, COULOMB_FRICTION_NM)
        off = J @ np.linalg.solve(H, D(np.linalg.solve(J, Xd_o)) - D(qd))
        assert np.linalg.norm(off) > 1.0  # m/s^2: the friction fed forward on other rates than the arm's
        np.testing.assert_allclose(accel, Xdd_o + asked + off, atol=1e-8)


def test_inverse_kinematics_round_trip_and_reach():
    for X in ([0.6, 0.0, -0.25], [0.4, 0.25, -0.3], [0.85, 0.0, -0.1]):
        np.testing.assert_allclose(tip_position_m(inverse_kinematics_rad(np.array(X), WamGeometry())), X, atol=1e-12)
    with pytest.raises(ValueError, match="out of the arm's reach"):
        inverse_kinematics_rad(np.array([1.2, 0.0, 0.0]), WamGeometry())


def test_least_squares_recovers_parameters_from_clean_synthetic_data():
    rng = np.random.default_rng(7)
    beta = np.array([0.5, -0.09, 0.42, 0.78, 0.38, 0.05, 0.1, 1.2, 2.0, 1.0])
    S = np.array([1.0, 1.5, 0.6])
    q, qd, qdd = rng.normal(size=(3, 300, 3))
    torque = np.array([regressor(a, b, c)[0] @ beta + regressor(a, b, c)[1] + S * np.sign(b) for a, b, c in zip(q, qd, qdd)])
    Lambda, Pi = stacked_regression(q, qd, qdd, torque)
    np.testing.assert_allclose(least_squares(Lambda, Pi), np.concatenate([beta, S]), rtol=1e-9)
    Lambda, Pi = stacked_regression(q, qd, qdd, torque, coulomb_nm=S)
    np.testing.assert_allclose(least_squares(Lambda, Pi), beta, rtol=1e-9)
    with pytest.raises(ValueError, match="rank"):
        least_squares(Lambda[:, :5] @ np.ones((5, 10)), Pi)
    # A ramp up breaks away at G + S and one down at G - S: S = (4.34 - 3.10) / 2.
    assert coulomb_from_ramps([4.34], [3.10])[0] == pytest.approx(0.62)


def test_trajectories_hand_worked():
    X, Xd, _ = Probing()(0.5 + 0.5)  # halfway down the first descent
    assert X[2] == pytest.approx(-0.25) and Xd[2] == pytest.approx(-1.875 * 0.10 / 1.0)
    quadrant = Quadrant()
    np.testing.assert_allclose(quadrant(quadrant.corner_times_s[1])[0], np.array(quadrant.corner_m) + [quadrant.a_m, 0, 0], atol=1e-12)


def test_the_ramp_read_at_breakaway_and_at_its_two_degrees_hand_worked():
    """A ramp of 1 N m/s whose joint holds (its bristles give 0.02 degrees) until 0.5 N m, then
    turns past it as theta = 0.02 + (tau - 0.5)^2 / 2 degrees: it breaks away (0.1 degree) at
    tau = 0.5 + sqrt(2 x 0.08) = 0.90 N m and reaches the seed's 2 degrees at
    0.5 + sqrt(2 x 1.98) = 2.49 N m."""
    from tactile_drake.identification.coulomb_ramp import breakaway_torque_nm, stop_torque_nm

    torque = np.arange(0.0, 3.0, 1e-4)
    turn_deg = np.where(torque < 0.5, 0.02 * torque / 0.5, 0.02 + (torque - 0.5) ** 2 / 2.0)
    log = np.column_stack([torque, np.radians(turn_deg), np.zeros_like(torque)])
    assert breakaway_torque_nm(log) == pytest.approx(0.5 + np.sqrt(2 * 0.08), abs=2e-4)
    assert stop_torque_nm(log) == pytest.approx(0.5 + np.sqrt(2 * 1.98), abs=2e-4)
    assert np.isnan(stop_torque_nm(log[:100]))


def test_the_quadrant_at_the_seeds_peak_speed_hand_worked():
    """The arc of a quarter ellipse at a constant angular rate w = v / (0.5 (a + b)) peaks at
    w a at the end of its long axis: 0.1 pi m/s on the arc asks lines at 0.1 pi x 0.16 / 0.20 =
    0.2513 m/s; sampled over a loop, the largest commanded speed is 0.1 pi."""
    quadrant = Quadrant.with_peak_speed(0.1 * np.pi)
    assert quadrant.speed_m_per_s == pytest.approx(0.08 * np.pi)
    times = np.linspace(quadrant.rest_s, quadrant.rest_s + quadrant.loop_s, 20001)
    speeds = [np.linalg.norm(quadrant(t)[1]) for t in times]
    assert max(speeds) == pytest.approx(0.1 * np.pi, rel=1e-6)
    assert Quadrant().peak_speed_m_per_s == pytest.approx(0.125)  # 0.1 m/s lines: 0.1 x 0.20 / 0.16


def test_the_probing_raster_advances_the_base_after_each_row():
    """Three cycles a row: cycles 0-2 step out 6.67 mm each, the last of them ends by turning the
    base 0.02 rad instead; cycles 3-5 step back in on the turned line; the target is continuous."""
    probing = Probing(cycles_per_row=3, base_advance_rad=0.02)
    start, radial = np.array(probing.start_m), np.array([1.0, 0.0, 0.0])
    assert probing.cycle_base(2)[1:] == ("base", 0.02)
    turned = lambda p: np.array([np.cos(0.02) * p[0] - np.sin(0.02) * p[1], np.sin(0.02) * p[0] + np.cos(0.02) * p[1], p[2]])
    np.testing.assert_allclose(probing.cycle_base(3)[0], turned(start + 2 * probing.step_m * radial), atol=1e-12)
    np.testing.assert_allclose(probing.cycle_base(5)[0], turned(start), atol=1e-12)
    assert probing.cycle_base(3)[1:] == ("radial", -probing.step_m)
    for k in range(6):  # each cycle ends where the next begins
        np.testing.assert_allclose(probing(probing.cycle_start_s(k + 1) - 1e-9)[0], probing.cycle_base(k + 1)[0], atol=1e-6)
    # Without a raster, the old path: every cycle steps on out.
    np.testing.assert_allclose(Probing().cycle_base(4)[0], start + 4 * probing.step_m * radial, atol=1e-12)


@pytest.mark.parametrize("section, message", [
    ("{experiment: circle}", "minimum_impedance.experiment"),
    ("{controller: pid}", "minimum_impedance.controller"),
    ("{stiffness_n_per_m: -5}", "minimum_impedance.stiffness_n_per_m"),
    ("{joint_pd_stiffness_nm_per_rad: [1, 2]}", "minimum_impedance.joint_pd_stiffness_nm_per_rad"),
])
def test_bad_sections_name_their_key(section, message):
    with pytest.raises(ScenarioError, match=message):
        load_scenario_text(f"arm: wam\ntask: minimum_impedance\nminimum_impedance: {section}\n")


# End to end: one worker identifies the arm once and runs them all.
pytestmark_e2e = pytest.mark.xdist_group("wam")


@pytest.fixture(scope="module")
def identified():
    from tactile_drake.identification.wam_experiments import identify

    return identify(0.001)


@pytestmark_e2e
def test_identification_meets_the_seeds_procedure(identified, wam_plant):
    from tactile_drake.arms.wam import COULOMB_FRICTION_NM
    from tactile_drake.identification.regression import relative_errors

    plant, context, instance = wam_plant
    truth = true_base_parameters(plant, context, instance)
    assert max(relative_errors(identified.base_parameters, truth).values()) <= 0.01
    noisy = relative_errors(identified.base_parameters_noisy, truth)
    assert max(noisy.values()) <= 0.10
    assert max(noisy["m2 r2"], noisy["m3 r3"]) <= 0.02
    assert np.all(np.abs(identified.ramp_coulomb_nm - COULOMB_FRICTION_NM) <= 0.10 * COULOMB_FRICTION_NM)
    # The ramp reads high (it sees the joint move a little after it broke away), never low.
    assert np.all(identified.ramp_coulomb_nm >= COULOMB_FRICTION_NM)


@pytestmark_e2e
def test_sinusoid_tracks_within_millimetres_at_five_newtons_per_metre(identified, tmp_path):
    result = run(load_scenario(SCENARIOS / "wam_sinusoid.yaml"), tmp_path, progress=False)
    s = result.summary
    assert s["status"] == "ok"
    assert s["rms_tracking_error_m"] <= 0.005
    torque = s["torque_rms_nm"]
    for joint in (1, 2):  # joints 2 and 3, as the seed's Fig. 4
        assert torque["gravity"][joint] > torque["friction"][joint] > torque["pd"][joint]
    assert np.abs(result.log["plant_state"][:, 2]).max() < 1e-3  # the roll stays locked
    assert (tmp_path / "minimum_impedance.png").is_file()


def _probe(tmp_path, name, **changes):
    scenario = load_scenario(SCENARIOS / "wam_probing.yaml")
    for key, value in changes.items():
        setattr(scenario.spec, key, value)
    return run(scenario, tmp_path / name, progress=False, plots=False).summary


@pytestmark_e2e
def test_probing_impact_is_independent_of_k_and_far_below_stiff_control(identified, tmp_path):
    soft, stiff = _probe(tmp_path, "k5", stiffness_n_per_m=5.0), _probe(tmp_path, "k125", stiffness_n_per_m=125.0)
    assert soft["impact_peak_force_n"] == pytest.approx(stiff["impact_peak_force_n"], rel=0.25)
    assert 8.0 < soft["impact_peak_force_n"] < 40.0  # of the seed's order (about 20 N)
    assert stiff["impulse_per_cycle_n_s"] > soft["impulse_per_cycle_n_s"] > 0.0
    # Against the stiff controller, even at the sweep's stiffest K (the shipped scenario's is 25).
    pd = _probe(tmp_path, "pd", controller="joint_pd")
    assert pd["impulse_per_cycle_n_s"] >= 5.0 * stiff["impulse_per_cycle_n_s"]


@pytestmark_e2e
def test_the_hard_block_strike_matches_the_hand_worked_one(identified, tmp_path):
    """The acrylic cap on hard wood (wam_probing_hard_block.yaml), to just after its strike: the
    force sensor's filtered peak is within 12 % of the hand-worked strike's on the hydroelastic
    law (measured: 100.0 against 93.8 N; the hand-worked dashpot is linear where SAP's
    dissipation grows with the stiffness) and below Hertz's (132.8 N); it is five times and more
    the soft library wood's 16 N, and the sensor's reading follows the true force within its
    noise and steps."""
    from tactile_drake.core.scoring import true_force_n
    from tactile_drake.runs.hard_block_study import hand_worked_peaks, strike_of_run
    from tactile_drake.tasks.minimum_impedance import sensor_force_n
    from tactile_drake.world.contact_probe import shape_depth_m

    scenario = load_scenario(SCENARIOS / "wam_probing_hard_block.yaml")
    scenario.duration_s = 1.2  # the strike is at 1.0 s
    result = run(scenario, tmp_path, progress=False, plots=False)
    peak = result.summary["impact_peak_force_n"]
    mass, speed, impulse = strike_of_run(result.log)
    block = scenario.objects[0]
    hand = hand_worked_peaks(mass, speed, impulse / (mass * speed) - 1.0, block.material.youngs_modulus_pa, shape_depth_m(block.shape, block.size_m), 0.001)
    assert peak == pytest.approx(hand["hand_worked_filtered_peak_n"], rel=0.12)
    assert peak < hand["hertz_filtered_peak_n"]
    assert peak > 80.0
    # The weld's reaction is the contact force (the cap is massless): the reading's magnitude
    # follows the truth's within its noise and steps (0.17 N measured, through a 118 N strike).
    assert np.max(np.abs(sensor_force_n(result.log) - true_force_n(result.log))) < 0.5


@pytestmark_e2e
@pytest.mark.parametrize("controller", full_tier_except(("inverse_dynamics", "joint_pd")))
def test_stiff_controllers_track_free_space_and_push_hard(identified, tmp_path, controller):
    sinusoid = load_scenario(SCENARIOS / "wam_sinusoid.yaml")
    sinusoid.spec.controller = controller
    # Millimetres, not better than minimum impedance at 5 N/m: neither compensates Coulomb
    # friction (the stock controller has none), which stiff gains only shrink (5.3 and 3.5 mm).
    assert run(sinusoid, tmp_path / "s", progress=False, plots=False).summary["rms_tracking_error_m"] < 0.01
    ours, stiff = _probe(tmp_path, "k125", stiffness_n_per_m=125.0), _probe(tmp_path, "stiff", controller=controller)
    assert stiff["impulse_per_cycle_n_s"] >= 5.0 * ours["impulse_per_cycle_n_s"]


@pytest.mark.full
@pytestmark_e2e
def test_sinusoid_error_falls_as_k_rises(identified, tmp_path):
    base = load_scenario(SCENARIOS / "wam_sinusoid.yaml")
    errors = []
    for k in (5.0, 25.0, 125.0):
        scenario = copy.deepcopy(base)
        scenario.spec.stiffness_n_per_m = k
        errors.append(run(scenario, tmp_path / f"k{k:g}", progress=False, plots=False).summary["rms_tracking_error_m"])
    assert errors[0] > errors[1] > errors[2]


@pytest.mark.full
@pytestmark_e2e
def test_fig6_under_the_printed_law_is_a_line_through_the_impacts_own_impulse(identified, tmp_path):
    """Seed 001 Fig. 6 as the paper ran it (the printed law): the impulse per cycle against K at
    5, 25 and 125 N/m (25 times) lies on a line, R^2 >= 0.98, whose intercept (K -> 0) is the
    impact's own impulse, positive. The corrected law's friction feed-forward on the desired rates
    keeps pushing a blocked arm (about S per joint, whatever K), so at 5 N/m its force after the
    impact is over the printed law's by more than 1 N."""
    from tactile_drake.runs.minimum_impedance_study import linear_fit

    stiffness = (5.0, 25.0, 125.0)
    printed = {k: _probe(tmp_path, f"printed_k{k:g}", stiffness_n_per_m=k, law="printed") for k in stiffness}
    _, intercept, r2 = linear_fit(stiffness, [printed[k]["impulse_per_cycle_n_s"] for k in stiffness])
    assert r2 >= 0.98
    assert intercept > 0.0
    corrected = _probe(tmp_path, "corrected_k5", stiffness_n_per_m=5.0, law="corrected")
    assert corrected["force_after_impact_n"] > printed[5.0]["force_after_impact_n"] + 1.0


@pytestmark_e2e
def test_quadrant_corners_within_millimetres_at_its_slower_speed(identified, tmp_path):
    """Seed 001 Fig. 3b at K = 5 N/m, its lines at 0.1 m/s (the arc peaking at 0.125 m/s): the
    error 50 ms after each velocity corner within 5 mm (3.5, 2.3, 3.1 mm here), the loop's RMS,
    which the slow joints' stiction sets, within 20 mm (14.6 mm). At the seed's 0.1 pi m/s the
    same arm lags 10-70 mm at the corners (docs/seed001_minimum_impedance.md)."""
    scenario = load_scenario(SCENARIOS / "wam_quadrant.yaml")
    scenario.spec.quadrant_peak_speed_m_per_s = 0.125
    s = run(scenario, tmp_path, progress=False, plots=False).summary
    assert s["status"] == "ok" and s["quadrant_peak_speed_m_per_s"] == pytest.approx(0.125)
    assert len(s["quadrant_corner_errors_m"]) == 3 and max(s["quadrant_corner_errors_m"]) <= 0.005
    assert s["rms_tracking_error_m"] <= 0.020
