"""The arm model against the seed's kinematics (eqs. 7-8), gravity (eq. 1) and stiffness; its
pinocchio evaluation against the Drake plant's own, and the plant-to-pinocchio conversion on
every arm."""

import numpy as np
import pinocchio as pin
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from tactile_drake.arms import arm_description
from tactile_drake.arms.elastic import elastic_arm, set_arm_angles
from tactile_drake.arms.parse import add_arm, arm_model_plant
from tactile_drake.arms.tsetserukou import TSETSERUKOU_JOINTS, forearm_contact_stiffness_n_per_m
from tactile_drake.perception.arm_model import ArmModel, apply_model_errors, planar_gravity_torque_nm
from tactile_drake.perception.pinocchio_model import PinocchioArmTerms, pinocchio_model

L1, L2 = 0.308, 0.241


def seed_elbow_and_tip(theta):
    s, c = np.sin(theta), np.cos(theta)
    p_e = np.array([L1 * s[0] * c[1], L1 * s[1], -L1 * c[0] * c[1]])  # eq. (8)
    p_t = np.array(  # eq. (7)
        [
            L2 * (s[0] * s[1] * s[2] * s[3] + c[0] * c[2] * s[3] + s[0] * c[1] * c[3]) + L1 * s[0] * c[1],
            -L2 * (c[1] * s[2] * s[3] - s[1] * c[3]) + L1 * s[1],
            -L2 * (c[0] * s[1] * s[2] * s[3] - s[0] * c[2] * s[3] + c[0] * c[1] * c[3]) - L1 * c[0] * c[1],
        ]
    )
    return p_e, p_t


@pytest.fixture(scope="module")
def plant_and_arm():
    plant = MultibodyPlant(0.0)
    instance = add_arm(plant)
    plant.Finalize()
    return plant, elastic_arm(plant, instance)


def test_structure(plant_and_arm):
    plant, arm = plant_and_arm
    assert plant.num_positions() == 8 and arm.num_joints == 4
    # actuators sit on the motor joints only, in joint order
    names = [plant.get_joint_actuator(i).joint().name() for i in plant.GetJointActuatorIndices()]
    assert names == ["j1_motor", "j2_motor", "j3_motor", "j4_motor"]


def test_kinematics_match_seed_eqs_7_and_8(plant_and_arm):
    plant, arm = plant_and_arm
    context = plant.CreateDefaultContext()
    forearm = plant.GetBodyByName("forearm")
    for theta in np.random.default_rng(0).uniform(-1.5, 1.5, size=(20, 4)):
        set_arm_angles(plant, context, arm, theta)
        X = forearm.EvalPoseInWorld(context)
        p_e, p_t = seed_elbow_and_tip(theta)
        np.testing.assert_allclose(X.translation(), p_e, atol=1e-12)
        np.testing.assert_allclose(X.multiply([0, 0, -L2]), p_t, atol=1e-12)


def test_gravity_model_matches_seed_eq_1():
    # Point masses of eq. (1): the forearm (1.0 kg at 0.11 m), the upper arm 1.8 kg at 0.14 m.
    # The rotors turn on the shoulder base and load no joint.
    m1, l_m2 = 1.8, 0.14
    gravity = ArmModel()
    for t1, t4 in [(0.3, 0.7), (-0.5, 1.2), (1.0, 0.0)]:
        tau1, tau4 = planar_gravity_torque_nm(t1, t4, m1, 1.0, L1, l_m2, 0.11)
        tau = gravity.torque_nm([t1, 0.0, 0.0, t4])
        assert tau[0] == pytest.approx(tau1, rel=1e-6)
        assert tau[3] == pytest.approx(tau4, rel=1e-6)
    # hand-worked: arm horizontal forward, elbow straight: 9.81 (1.8 * 0.14 + 1.0 * 0.418) = 6.573 Nm
    assert gravity.torque_nm([np.pi / 2, 0, 0, 0])[0] == pytest.approx(6.5728, rel=1e-4)


def test_mass_matrix_is_block_diagonal(plant_and_arm):
    plant, arm = plant_and_arm
    context = plant.CreateDefaultContext()
    set_arm_angles(plant, context, arm, [0.3, 0.2, 0.4, 0.9])
    M = plant.CalcMassMatrix(context)
    assert np.abs(M[np.ix_(arm.link_v, arm.motor_v)]).max() == 0.0
    np.testing.assert_allclose(np.diag(M)[arm.motor_v], [0.02, 0.02, 0.005, 0.005])


def test_mass_error_scales_gravity():
    exact, heavy = ArmModel(), ArmModel(mass_scale=1.1)
    angles = [0.4, 0.0, 0.0, 0.8]
    np.testing.assert_allclose(heavy.torque_nm(angles), 1.1 * exact.torque_nm(angles), rtol=1e-9)


def test_spring_stiffness_gives_seed_k_r():
    # Seed eq. (4) with its worked inputs reduces to k = dtau / (P_C^2 dtheta): 0.0293 Nm over
    # 2.758e-4 rad at P_C = 0.175 m gives 3468.6 N/m; our elbow spring gives that at P_C.
    k_joint = TSETSERUKOU_JOINTS.spring_stiffness_nm_per_rad[3]
    assert k_joint / 0.175**2 == pytest.approx(3468.6, rel=0.01)
    # and equal full-scale deflection: k_s proportional to the sensor ranges
    ratio = TSETSERUKOU_JOINTS.spring_stiffness_nm_per_rad / TSETSERUKOU_JOINTS.sensor_full_scale_nm
    np.testing.assert_allclose(ratio, ratio[3], rtol=0.01)
    # Both springs in series at mid-forearm, elbow at 90 degrees: of the order of k_r.
    k = forearm_contact_stiffness_n_per_m([0, 0, 0, np.pi / 2], 0.12)
    assert 1000 < k < 10000


def test_forearm_point_and_jacobian_by_finite_differences():
    """The model's point d along the forearm lies on its axis, and its Jacobian (from the two
    computed at 0 and 1 m) matches central differences of the point's position."""
    model = ArmModel()
    link, d, h = np.radians([25.0, 10.0, -15.0, 70.0]), 0.137, 1e-6
    point, J = model.forearm_point_jacobian(link, d)
    elbow, tip = model.forearm_line_m(link)
    np.testing.assert_allclose(point, elbow + d * (tip - elbow) / np.linalg.norm(tip - elbow), atol=1e-12)
    assert np.linalg.norm(tip - elbow) == pytest.approx(model.arm.params.forearm_length_m)
    for i in range(4):
        step = np.zeros(4)
        step[i] = h
        ahead, _ = model.forearm_point_jacobian(link + step, d)
        behind, _ = model.forearm_point_jacobian(link - step, d)
        np.testing.assert_allclose((ahead - behind) / (2 * h), J[:, i], atol=1e-7)


@pytest.mark.parametrize("mass_scale, com_offset_m", [(1.0, 0.0), (1.1, 0.01)])
def test_pinocchio_model_matches_the_drake_plant(mass_scale, com_offset_m):
    """At 50 random angles and rates, every method of the model evaluated through pinocchio
    equals the Drake plant's own evaluation (`engine="drake"`, the link side of the plant with
    its rotors) to 1e-12, exact and with an identified model's errors; the forearm's point
    Jacobian also equals Drake's at that point directly."""
    fast = ArmModel(mass_scale=mass_scale, com_offset_m=com_offset_m)
    drake = ArmModel(mass_scale=mass_scale, com_offset_m=com_offset_m, engine="drake")
    plant, instance = arm_model_plant("tsetserukou")
    context = plant.CreateDefaultContext()
    apply_model_errors(plant, context, instance, mass_scale, com_offset_m)
    forearm = plant.GetBodyByName("forearm", instance)
    rng = np.random.default_rng(7)
    for q, v, d in zip(rng.uniform(-np.pi, np.pi, (50, 4)), rng.uniform(-2.0, 2.0, (50, 4)), rng.uniform(0.0, 0.3, 50)):
        np.testing.assert_allclose(fast.torque_nm(q), drake.torque_nm(q), rtol=0, atol=1e-12)
        np.testing.assert_allclose(fast.mass_matrix(q), drake.mass_matrix(q), rtol=0, atol=1e-12)
        np.testing.assert_array_equal(fast.mass_matrix(q), fast.mass_matrix(q).T)
        np.testing.assert_allclose(fast.coriolis_torque_nm(q, v), drake.coriolis_torque_nm(q, v), rtol=0, atol=1e-12)
        for ours, theirs in zip(fast.forearm_line_m(q), drake.forearm_line_m(q)):
            np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12)
        for ours, theirs in zip(fast.forearm_point_jacobian(q, d), drake.forearm_point_jacobian(q, d)):
            np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12)
        set_arm_angles(plant, context, drake.arm, q)
        world = plant.world_frame()
        J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, forearm.body_frame(), [0.0, 0.0, -d], world, world)
        np.testing.assert_allclose(fast.forearm_point_jacobian(q, d)[1], J[:, drake.arm.link_v], rtol=0, atol=1e-12)
    exact = ArmModel()
    assert (np.abs(fast.torque_nm(q) - exact.torque_nm(q)).max() > 1e-2) == (mass_scale != 1.0)


def test_the_model_caches_its_results_at_the_same_angles():
    """Results that depend on the angles alone are computed once while the angles are the same
    (by value, even in another array), again when they change (even in place), and the caller
    gets copies that it may change."""
    model = ArmModel()
    calls = []
    terms = model._terms
    for name in ("torque_nm", "mass_matrix", "axis_terms"):
        method = getattr(terms, name)
        setattr(terms, name, lambda *args, _m=method, _n=name: calls.append(_n) or _m(*args))
    q = np.array([0.3, -0.2, 0.5, 1.0])
    for _ in range(3):
        model.torque_nm(q)
        model.mass_matrix(list(q))
        model.forearm_line_m(q.copy())
        model.forearm_point_jacobian(q, 0.1)
    assert calls == ["torque_nm", "mass_matrix", "axis_terms"]
    tau = model.torque_nm(q)
    tau[:] = 0.0
    assert np.abs(model.torque_nm(q)).max() > 0.1
    q[3] = 0.2
    moved = model.torque_nm(q)
    assert calls[-1] == "torque_nm" and len(calls) == 4
    np.testing.assert_allclose(moved, ArmModel(engine="drake").torque_nm(q), atol=1e-12)


def _chain(plant, instance, name):
    """The arm's joints in the order of its angles (an elastic arm's link-side joints)."""
    return [plant.GetJointByName(joint, instance) for joint in arm_description(name).joint_names]


def _reflected_inertia(plant, context, joint) -> float:
    actuators = [plant.get_joint_actuator(i) for i in plant.GetJointActuatorIndices()]
    return sum(a.calc_reflected_inertia(context) for a in actuators if a.joint().index() == joint.index())


BODY_FRAMES = {
    "tsetserukou": {"roll_link", "pitch_link", "upper_arm", "forearm"},
    "wam": {"wam_link1", "wam_shoulder", "wam_upper_arm", "wam_forearm", "wam_probe_cap"},
    "planar3": {"link1", "link2", "link3", "tip"},
    "planar4": {"link1", "link2", "link3", "link4", "tip"},
    "panda": {f"panda_link{k}" for k in range(1, 9)} | {"panda_hand", "panda_hand_tcp", "panda_leftfinger", "panda_rightfinger"},
}


@pytest.mark.parametrize("name", sorted(BODY_FRAMES))
def test_every_arm_converts_to_pinocchio(name):
    """The conversion serves any arm of the registry: the WAM (joint frames turned against their
    bodies, a massless link, its probe's cap welded on the force sensor), the planar arm (a tip
    body welded to its last link, lumped into it) and the elastic arm (its motor joints and rotors
    left out), with rotor inertias on the actuators (the armature): gravity, mass matrix, bias
    term and every body's pose equal the plant's at random angles and rates."""
    plant, instance = arm_model_plant(name)
    context = plant.CreateDefaultContext()
    joints = _chain(plant, instance, name)
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        actuator.SetRotorInertia(context, 1e-4 * (1 + int(index)))
        actuator.SetGearRatio(context, 50.0)
    model = pinocchio_model(plant, context, joints)
    terms = PinocchioArmTerms(model, joints[-1].child_body().name(), [1.0, 0.0, 0.0])
    data = model.createData()
    q_index = [joint.position_start() for joint in joints]
    v_index = [joint.velocity_start() for joint in joints]
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, v = rng.uniform(-np.pi, np.pi, len(joints)), rng.uniform(-2.0, 2.0, len(joints))
        q_all, v_all = np.zeros(plant.num_positions()), np.zeros(plant.num_velocities())
        q_all[q_index], v_all[v_index] = q, v
        plant.SetPositions(context, q_all)
        plant.SetVelocities(context, v_all)
        np.testing.assert_allclose(terms.torque_nm(q), -plant.CalcGravityGeneralizedForces(context)[v_index], rtol=0, atol=1e-12)
        np.testing.assert_allclose(terms.mass_matrix(q), plant.CalcMassMatrix(context)[np.ix_(v_index, v_index)], rtol=0, atol=1e-12)
        np.testing.assert_allclose(terms.coriolis_torque_nm(q, v), plant.CalcBiasTerm(context)[v_index], rtol=0, atol=1e-12)
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        for frame in model.frames:
            if frame.type == pin.FrameType.BODY:
                X_WB = plant.GetBodyByName(frame.name, instance).EvalPoseInWorld(context)
                np.testing.assert_allclose(data.oMf[model.getFrameId(frame.name)].homogeneous, X_WB.GetAsMatrix4(), rtol=0, atol=1e-12)
    assert {frame.name for frame in model.frames if frame.type == pin.FrameType.BODY} == BODY_FRAMES[name]
    assert model.nq == model.nv == len(joints)
    np.testing.assert_array_equal(model.armature, [_reflected_inertia(plant, context, joint) for joint in joints])


def test_a_joint_before_its_parent_is_refused():
    """The chain's joints come parent first: a joint whose parent is the child of a later joint
    (or of a joint outside the list) is an error that names it."""
    plant, instance = arm_model_plant("planar3")
    joints = _chain(plant, instance, "planar3")
    with pytest.raises(ValueError, match="j2"):
        pinocchio_model(plant, plant.CreateDefaultContext(), [joints[1], joints[0], joints[2]])
    with pytest.raises(ValueError, match="j3"):
        pinocchio_model(plant, plant.CreateDefaultContext(), joints[:1] + joints[2:])
