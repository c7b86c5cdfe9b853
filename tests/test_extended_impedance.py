"""Seed 002's systems inside small diagrams, and the task end to end against the truth.

Tolerances: free-motion tip RMS error <= 0.2 mm; the dwell's measured
force within 3 % of K_d K_e (x_d - x_wall) / (K_d + alpha K_e); halving the plant step changes
the steady force by <= 1 % (full tier); the W = I null-motion jump at impact several times W = H's,
W = H's own jump shrinking with the control period as a sample-and-hold's does (full tier).
"""

import dataclasses

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.geometry import AddContactMaterial, ProximityProperties, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import (
    AddMultibodyPlant,
    CoulombFriction,
    ExternallyAppliedSpatialForce,
)
from pydrake.multibody.tree import PrismaticJoint, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantValueSource, ConstantVectorSource

from tactile_drake.arms import arm_description
from tactile_drake.arms.parse import add_arm
from tactile_drake.arms.planar3 import SENSOR_JOINT, TIP_BODY, TIP_SPHERE_RADIUS_M
from tactile_drake.base.paths import examples_dir
from tactile_drake.control.extended_impedance_controller import (
    ExtendedImpedanceController,
    ImpedanceGains,
)
from tactile_drake.control.extended_impedance_law import DIAGNOSTICS, impedance_command
from tactile_drake.control.redundancy import null_jacobian, null_space_basis
from tactile_drake.control.rigid_arm_model import P_TIP_S, PlanarArmModel
from planar_null_motion import true_null_motion
from tactile_drake.core.scenario import ScenarioError
from tactile_drake.tasks.scenario_file import load_scenario, load_scenario_text
from tactile_drake.core.scoring import SUMMARY_KEYS
from tactile_drake.hardware.force_torque_sensor import WristForceTorqueSensor
from tactile_drake.runs.runner import run
from tactile_drake.tasks.extended_impedance import true_tip_m
from tactile_drake.world.truth import TRUTH
from tactile_drake.world.wall_contact import (
    POINT,
    add_wall,
    calibrated_wall_modulus_pa,
    hydroelastic_force_n,
    hydroelastic_stiffness_n_per_m,
)

SCENARIO = examples_dir() / "scenarios" / "extended_impedance_wall.yaml"
K_E = 2.0e5
# The IDIC run (a session fixture, one per worker) is read by most tests here: keep them on one
# worker, so that it is run once (45 s).
pytestmark = pytest.mark.xdist_group("extended_impedance_3link")


def with_spec(scenario, **changes):
    """The scenario with its extended_impedance section changed."""
    return dataclasses.replace(scenario, spec=dataclasses.replace(scenario.spec, **changes))


@pytest.fixture(scope="session")
def idic_run(tmp_path_factory):
    return run(load_scenario(SCENARIO), tmp_path_factory.mktemp("idic"), progress=False)


@pytest.fixture(scope="session")
def identity_run(tmp_path_factory):
    """W = I up to 0.5 s past the first impact (what its test reads), to keep the tier short;
    examples/extended_impedance.py runs it whole."""
    scenario = with_spec(load_scenario(SCENARIO), controller="general", weighting="identity")
    return run(dataclasses.replace(scenario, duration_s=3.2), tmp_path_factory.mktemp("identity"), progress=False, plots=False)


# --- The wall's contact --------------------------------------------------------------------


def pressed_ball(approximation: str, push_n: float = 56.0):
    """A 1 kg ball of the tip's radius on a damped prismatic joint along x, pushed with `push_n`
    into the wall, its surface at x = 0; settled. Returns (penetration, contact force), m, N."""
    builder = DiagramBuilder()
    config = arm_description("planar3").default_plant_config()
    config.discrete_contact_approximation = approximation
    plant, _ = AddMultibodyPlant(config, builder)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    ball = plant.AddRigidBody("ball", SpatialInertia.SolidSphereWithMass(1.0, TIP_SPHERE_RADIUS_M))
    joint = plant.AddJoint(PrismaticJoint("x", plant.world_frame(), ball.body_frame(), [1.0, 0.0, 0.0], damping=400.0))
    plant.AddJointActuator("push", joint)
    props = ProximityProperties()
    AddContactMaterial(0.0, 2.0 * K_E, CoulombFriction(0.0, 0.0), props)
    plant.RegisterCollisionGeometry(ball, RigidTransform(), Sphere(TIP_SPHERE_RADIUS_M), "ball", props)
    add_wall(plant, 0.0, POINT, K_E)
    plant.Finalize()
    push = builder.AddSystem(ConstantVectorSource([push_n]))
    builder.Connect(push.get_output_port(), plant.get_actuation_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    joint.set_translation(context, -TIP_SPHERE_RADIUS_M)
    simulator.AdvanceTo(0.3)
    results = plant.get_contact_results_output_port().Eval(context)
    penetration = joint.get_translation(context) + TIP_SPHERE_RADIUS_M
    return penetration, abs(results.point_pair_contact_info(0).contact_force()[0])


def test_point_contact_is_the_seeds_linear_spring():
    """The lagged approximation at rest: f = K_e delta to 1e-6 (so 56 N at 0.28 mm); SAP's own
    linear model regularises the stiff contact and comes out stiffer."""
    penetration, force = pressed_ball("lagged")
    assert force == pytest.approx(56.0, rel=1e-6)
    assert force / penetration == pytest.approx(K_E, rel=1e-6)
    penetration_sap, force_sap = pressed_ball("sap")
    assert force_sap / penetration_sap > 1.003 * K_E


def test_hydroelastic_wall_is_calibrated_to_k_e_near_56_n():
    modulus, penetration = calibrated_wall_modulus_pa(K_E, TIP_SPHERE_RADIUS_M)
    assert hydroelastic_force_n(modulus, penetration, TIP_SPHERE_RADIUS_M) == pytest.approx(56.0, rel=1e-9)
    assert hydroelastic_stiffness_n_per_m(modulus, penetration, TIP_SPHERE_RADIUS_M) == pytest.approx(K_E, rel=1e-4)
    # F ~ delta^2: the penetration at 56 N is about twice the linear spring's 0.28 mm.
    assert penetration == pytest.approx(2 * 56.0 / K_E, rel=0.02)


# --- The systems in small diagrams ---------------------------------------------------------


def test_wrist_sensor_reads_the_force_the_tip_exerts():
    """A force F applied at the tip point of the arm, held still by the static torques
    tau = -J^T F: the sensor reads -F (the tip's force on what pushes it) plus the tip's weight,
    in its own frame, and the moment of that about its origin."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(arm_description("planar3").default_plant_config(), builder)
    instance = add_arm(plant, "planar3")
    plant.Finalize()
    q = np.array([-1.615, 2.111, 1.444])
    plant.SetDefaultPositions(instance, q)
    tip = plant.GetBodyByName(TIP_BODY, instance)
    push_W = np.array([-30.0, 12.0, 0.0])  # on the tip, world frame, at the tip point
    model = PlanarArmModel("planar3")
    terms = model.terms(q, np.zeros(3))
    hold = builder.AddSystem(ConstantVectorSource(-terms.J.T @ push_W[:2]))  # statics: tau + J^T F = 0
    builder.Connect(hold.get_output_port(), plant.get_actuation_input_port())
    applied = ExternallyAppliedSpatialForce()
    applied.body_index = tip.index()
    applied.p_BoBq_B = P_TIP_S
    applied.F_Bq_W = SpatialForce(np.zeros(3), push_W)
    source = builder.AddSystem(ConstantValueSource(AbstractValue.Make([applied])))
    builder.Connect(source.get_output_port(), plant.get_applied_spatial_force_input_port())
    sensor = builder.AddSystem(WristForceTorqueSensor(plant, plant.GetJointByName(SENSOR_JOINT, instance).index(), 0.0, 0.0))
    builder.Connect(plant.get_reaction_forces_output_port(), sensor.GetInputPort("reaction_forces"))
    zeros = builder.AddSystem(ConstantVectorSource(np.zeros(6)))
    builder.Connect(zeros.get_output_port(), sensor.GetInputPort("noise"))
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(0.01)
    context = sensor.GetMyContextFromRoot(simulator.get_context())
    plant_context = plant.GetMyContextFromRoot(simulator.get_context())
    assert np.abs(plant.GetVelocities(plant_context)).max() < 1e-9  # held still
    R_WS = plant.EvalBodyPoseInWorld(plant_context, tip).rotation().matrix()
    np.testing.assert_allclose(R_WS @ sensor.GetOutputPort("force_S_n").Eval(context), -push_W + [0, 0, 0.02 * 9.81], atol=1e-6)
    # The moment about the sensor's origin of the force at the tip point, 15 mm further out.
    np.testing.assert_allclose(R_WS @ sensor.GetOutputPort("torque_S_nm").Eval(context), np.cross(R_WS @ P_TIP_S, -push_W) + np.cross(R_WS @ P_TIP_S, [0, 0, 0.02 * 9.81]), atol=1e-6)


@pytest.mark.parametrize("law, weighting", [("idic", "inertia"), ("general", "identity"), ("operational_space", "inertia")])
def test_controller_system_runs_the_law_on_its_inputs(law, weighting):
    """The system's first sample (at initialization) is `impedance_command` of its inputs, the
    sensor's force turned into the world by the model's own orientation of the sensor."""
    model = PlanarArmModel("planar3")
    controller = ExtendedImpedanceController(model, law, weighting, ImpedanceGains(), 0.004)
    context = controller.CreateDefaultContext()
    q, v = np.array([-0.9, 1.2, 0.8]), np.array([0.2, -0.4, 0.6])
    force_S = np.array([20.0, -5.0, 0.1])
    desired = np.array([0.6, -0.1, 0.1, 0.2, 0.3, -0.3])
    controller.GetInputPort("joint_angles_rad").FixValue(context, q)
    controller.GetInputPort("joint_velocities_rad_per_s").FixValue(context, v)
    controller.GetInputPort("force_S_n").FixValue(context, force_S)
    controller.GetInputPort("tip_desired").FixValue(context, desired)
    simulator = Simulator(controller, context)
    simulator.Initialize()
    terms = PlanarArmModel("planar3").terms(q, v)
    f_W = (terms.R_WS @ force_S)[:2]
    tau, diagnostics = impedance_command(terms, v, desired[:2], desired[2:4], desired[4:], f_W, law, weighting, 0.8, 60 * np.eye(2), 900 * np.eye(2), 100.0, 20.0)
    np.testing.assert_allclose(controller.GetOutputPort("joint_torque_nm").Eval(context), tau, rtol=1e-12)
    np.testing.assert_allclose(controller.GetOutputPort("diagnostics").Eval(context), diagnostics, rtol=1e-12)
    assert np.linalg.norm(f_W) == pytest.approx(np.linalg.norm(force_S[:2]), rel=1e-9)


def test_idic_needs_w_equal_h():
    with pytest.raises(ScenarioError, match="extended_impedance.weighting"):
        load_scenario_text("arm: planar3\ntask: extended_impedance\nduration_s: 9\nextended_impedance: {weighting: identity}")
    with pytest.raises(ScenarioError, match="^arm: the extended_impedance task runs on planar3"):
        load_scenario_text("task: extended_impedance\nduration_s: 9")
    with pytest.raises(ScenarioError, match="^plant_config.contact_model: the wall's contact is point"):
        load_scenario_text("arm: planar3\ntask: extended_impedance\nduration_s: 9\nplant_config: {contact_model: soft}")
    with pytest.raises(ScenarioError, match="^plant_config.time_step: the plant must step at least 10 times"):
        load_scenario_text("arm: planar3\ntask: extended_impedance\nduration_s: 9\nplant_config: {time_step: 0.001}")
    with pytest.raises(ScenarioError, match="^extended_impedance.desired_tip_mass_kg: a chosen tip inertia is eq. 22"):
        load_scenario_text("arm: planar3\ntask: extended_impedance\nduration_s: 9\nextended_impedance: {desired_tip_mass_kg: 3.0}")


# --- The task end to end (default tier: the IDIC and the W = I runs) --------------------------


def test_idic_run_meets_the_seed(idic_run):
    s, log = idic_run.summary, idic_run.log
    assert set(SUMMARY_KEYS) <= set(s) and s["status"] == "ok"
    assert s["free_rms_error_m"] <= 0.2e-3
    assert s["first_contact_time_true_s"] == pytest.approx(2.67, abs=0.01)  # where the path crosses x = 0.65 m
    assert abs(s["steady_force_n"] - s["steady_force_formula_n"]) <= 0.03 * s["steady_force_formula_n"]
    # The sensor against the truth over the dwell, and the truth against K_e times the true
    # penetration: the wall is the seed's linear spring.
    assert s["steady_force_n"] == pytest.approx(s["steady_force_true_n"], rel=0.005)
    assert s["steady_force_true_n"] == pytest.approx(K_E * s["steady_penetration_m"], rel=0.002)
    # Inertial decoupling (eq. 25): the controller's extended Jacobian (its W, its model's H)
    # with the plant's own mass matrix, every 10th sample.
    assert s["lambda_e_offdiagonal_rel_from_plant"] < 1e-9
    # No truth into the controller: its force is the sensor's, which carries its noise.
    in_free = log["time_s"] < 2.5
    sensor_x = log["diagnostics"][in_free, DIAGNOSTICS["force_W_n"]][:, 0]
    assert 0.02 < sensor_x.std() < 0.2 and np.all(log["contact_truth"][in_free, TRUTH["force_n"]] == 0)


def test_the_logged_wrist_force_is_the_one_the_controller_read(idic_run):
    """The log's force_S_n is what the controller's last sample read (a hold sampled with it): in
    the plane, as large as the force that sample used (its diagnostics, in the world frame),
    where the sensor's port itself, which the plant moves on 100 times a period, would be up to
    the impact's force off. The first row, before any sample, is zero."""
    log = idic_run.log
    force_S, force_W = log["force_S_n"][1:], log["diagnostics"][1:, DIAGNOSTICS["force_W_n"]]
    np.testing.assert_allclose(np.linalg.norm(force_S[:, :2], axis=1), np.linalg.norm(force_W, axis=1), rtol=1e-9, atol=1e-9)
    assert not log["force_S_n"][0].any()


def test_w_identity_null_motion_jumps_at_impact(idic_run, identity_run):
    """W = H: x_N's error barely moves at impact; W = I (eq. 23, full Lambda_E): the impact force
    reaches the null motion through Lambda_E's coupling, a jump many times larger."""
    h, i = idic_run.summary, identity_run.summary
    assert h["null_velocity_error_jump"] < 0.15
    assert i["null_velocity_error_jump"] > 5 * h["null_velocity_error_jump"]
    assert i["lambda_e_offdiagonal_rel"] > 0.1
    assert i["lambda_e_offdiagonal_rel_from_plant"] > 0.1  # the plant's check sees the coupling too
    assert i["free_rms_error_m"] <= 0.2e-3
    # Both climb the manipulability the same way before the wall.
    t = identity_run.log["time_s"]
    before = (t > 0.1) & (t < 2.5)
    m = DIAGNOSTICS["manipulability_m2"]
    np.testing.assert_allclose(idic_run.log["diagnostics"][: len(t)][before, m], identity_run.log["diagnostics"][before, m], rtol=0.02)
    assert np.array_equal(idic_run.log["time_s"][: len(t)], t)


def test_free_motion_follows_the_null_velocity_it_asks_and_climbs_the_manipulability(idic_run):
    """Before the wall (0.1-2.5 s), from the plant's own state every 10th sample: the null
    velocity x_N' = J_N q' (J_N of the null basis weighted by H, at the true angles and rates)
    follows the desired x_Nd' that the controller asked (its diagnostics) to 2 % of that
    motion's RMS, and the manipulability sqrt(det(J J^T)) of the true angles rises by at least
    half (0.127 to 0.269 m^2 here, the gradient's climb of eq. 27)."""
    free, actual, manipulabilities = true_null_motion(idic_run, 0.1, 2.5)
    desired = idic_run.log["diagnostics"][free, DIAGNOSTICS["null_velocity_desired_rad_per_s"]].ravel()
    rms = lambda x: float(np.sqrt(np.mean(np.square(x))))
    assert rms(desired) > 0.5  # rad/s: the null motion is under way
    assert rms(actual[:, 0] - desired) <= 0.02 * rms(desired)
    assert manipulabilities[-1] >= 1.5 * manipulabilities[0]
    assert np.all(np.diff(manipulabilities) > -1e-4)  # and it climbs all the way


def test_plot_and_true_tip(idic_run, tmp_path):
    from tactile_drake.tasks.extended_impedance import plot_extended_impedance

    (path,) = plot_extended_impedance(idic_run.log, idic_run.summary, tmp_path, idic_run.station)
    assert path.stat().st_size > 20000
    tip = true_tip_m(idic_run.station, idic_run.log)
    # At the control samples (the diagnostics are held between them), the controller's model
    # tip from the quantised encoders is the truth's (6 um of quantisation over the reach).
    # A logger's sample at a control instant k T sees the controller's state before or after
    # that instant's update (the two events' times differ in the last bit): the sample of k T
    # or of (k - 1) T; and the controller reads the plant one 40 us step early or late for the
    # same reason (24 um at the path's 0.6 m/s).
    t = idic_run.log["time_s"]
    samples = np.flatnonzero(np.abs(t / 0.004 - np.round(t / 0.004)) < 1e-6)
    assert len(samples) > 2000
    model_tip = idic_run.log["diagnostics"][samples][:, DIAGNOSTICS["tip_m"]]
    now = np.linalg.norm(model_tip[1:] - tip[samples[1:]], axis=1)
    before = np.linalg.norm(model_tip[1:] - tip[samples[:-1]], axis=1)
    assert np.minimum(now, before).max() < 5e-5


# --- Longer cases -------------------------------------------------------------------------


@pytest.mark.full
def test_halving_the_plant_step_leaves_the_steady_force(idic_run, tmp_path):
    scenario = load_scenario(SCENARIO)
    halved = run(scenario.with_plant_config(time_step=scenario.plant_config.time_step / 2), tmp_path, progress=False, plots=False)
    change = abs(halved.summary["steady_force_n"] - idic_run.summary["steady_force_n"]) / idic_run.summary["steady_force_n"]
    assert change <= 0.01
    assert halved.summary["free_rms_error_m"] == pytest.approx(idic_run.summary["free_rms_error_m"], rel=0.2)


@pytest.mark.full
def test_w_equal_h_jump_is_the_sample_and_hold(idic_run, tmp_path):
    """The W = H jump scales with the control period (a zero-order hold's mismatch, O(T)): at
    1 kHz it is a quarter of 250 Hz's."""
    fast = run(with_spec(load_scenario(SCENARIO), control_period_s=0.001), tmp_path, progress=False, plots=False)
    ratio = idic_run.summary["null_velocity_error_jump"] / fast.summary["null_velocity_error_jump"]
    assert 3.0 < ratio < 5.0


@pytest.mark.full
def test_hydroelastic_wall_moves_the_steady_force_little(idic_run, tmp_path):
    """The hydroelastic wall (F ~ delta^2, dF/d delta = K_e at 56 N): twice the penetration at
    the dwell, the steady force within 3 % of the formula and within 1 % of point contact's."""
    hydro = run(load_scenario(SCENARIO).with_plant_config(contact_model="hydroelastic_with_fallback"), tmp_path, progress=False, plots=False)
    s, point = hydro.summary, idic_run.summary
    assert s["status"] == "ok" and s["free_rms_error_m"] <= 0.2e-3
    assert abs(s["steady_force_n"] - s["steady_force_formula_n"]) <= 0.03 * s["steady_force_formula_n"]
    assert s["steady_force_n"] == pytest.approx(point["steady_force_n"], rel=0.01)
    assert s["steady_penetration_m"] == pytest.approx(2 * point["steady_penetration_m"], rel=0.1)
    assert s["steady_force_n"] == pytest.approx(s["steady_force_true_n"], rel=0.005)



# --- The studies' pieces ----------------------------------------------------------------------


def test_stable_range_is_the_unbroken_run_about_the_seed():
    from tactile_drake.runs.extended_impedance_study import stable_range

    values = (25.0, 50.0, 100.0, 200.0, 400.0, 800.0)
    stable = {25.0: False, 50.0: True, 100.0: True, 200.0: True, 400.0: False, 800.0: True}
    assert stable_range(values, stable.get, 100.0) == [50.0, 200.0]  # 800 is stable but cut off
    assert stable_range(values, stable.get, 25.0) is None
    assert stable_range(values, stable.get, 150.0) is None


def test_a_mass_error_reshapes_the_model_inertia_and_a_uniform_one_does_not_move_the_null_space():
    """Link masses off by +10, -10, +10 %: the model's H is not a multiple of the file's, so
    the null Jacobian it weights moves (by 0.16 of its largest entry, 1.4). The same +10 % on
    every link scales H by 1.1 as a whole, but for the 20 g tip welded to the last link, which
    keeps its mass (0.08 % off): the W-weighted null Jacobian J_N = (V^T W V)^-1 V^T W, which
    a scale of W leaves, moves by under 1e-6."""
    q, v = np.array([0.3, 1.2, 0.8]), np.array([0.2, -0.1, 0.3])
    exact = PlanarArmModel().terms(q, v)
    alternating = PlanarArmModel(mass_error=[0.1, -0.1, 0.1]).terms(q, v)
    uniform = PlanarArmModel(mass_error=[0.1, 0.1, 0.1]).terms(q, v)
    np.testing.assert_allclose(uniform.H, 1.1 * exact.H, rtol=1e-3)
    V = null_space_basis(exact.J)
    np.testing.assert_allclose(null_jacobian(V, uniform.H), null_jacobian(V, exact.H), atol=1e-6)
    assert np.abs(null_jacobian(V, alternating.H) - null_jacobian(V, exact.H)).max() > 0.1
    with pytest.raises(ValueError, match="one fraction per moving link"):
        PlanarArmModel(mass_error=[0.1])
    with pytest.raises(ScenarioError, match="extended_impedance.model_mass_error"):
        load_scenario_text("arm: planar3\ntask: extended_impedance\nduration_s: 9\nextended_impedance: {model_mass_error: [0.1, 0.2]}")


@pytest.mark.full
def test_a_ten_percent_mass_error_couples_the_null_motion_the_plant_sees(idic_run, tmp_path):
    """The controller's link masses off by +10, -10, +10 %: its W = H is no longer the plant's,
    so Lambda_E, from the plant's own mass matrix, couples (eq. 25 no longer holds: 0.036 here,
    against rounding for the exact model), and the null motion's jump at the impact changes
    (0.099 rad/s, against 0.075). Free motion still tracks within the seed's 0.2 mm."""
    scenario = with_spec(load_scenario(SCENARIO), model_mass_error=[0.1, -0.1, 0.1])
    s = run(scenario, tmp_path, progress=False, plots=False).summary
    assert s["status"] == "ok" and s["free_rms_error_m"] <= 0.2e-3
    assert 0.01 < s["lambda_e_offdiagonal_rel_from_plant"] < 0.1
    assert idic_run.summary["lambda_e_offdiagonal_rel_from_plant"] < 1e-9
    assert abs(s["null_velocity_error_jump"] - idic_run.summary["null_velocity_error_jump"]) > 0.01


def test_a_chosen_tip_inertia_meets_the_seeds_criteria(idic_run, tmp_path):
    """Eq. 22 with the tip's desired inertia chosen, 3 kg (M_Ed = diag(3 I, Lambda_N)), under the
    general law: free motion within the seed's 0.2 mm, and the dwell force on its static law
    within 3 % (the impedance's statics do not depend on M_Ed); its torque is not eq. 23's, so the
    run differs from the IDIC's (measured: a peak of 289 N against 300 N)."""
    scenario = with_spec(load_scenario(SCENARIO), controller="general", desired_tip_mass_kg=3.0)
    s = run(scenario, tmp_path, progress=False, plots=False).summary
    assert s["status"] == "ok" and s["free_rms_error_m"] <= 0.2e-3
    assert abs(s["steady_force_n"] - s["steady_force_formula_n"]) <= 0.03 * s["steady_force_formula_n"]
    assert abs(s["peak_force_n"] - idic_run.summary["peak_force_n"]) > 1.0
