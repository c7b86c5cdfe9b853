"""The WAM's 3-DOF rigid-body model in closed form (seed 001 eqs. 3.1 and 3.7): tip kinematics,
the inertial regressor, its ten base parameters, and the model terms H, C q_dot, G a controller
evaluates. Plain functions of numbers; nothing here reads a plant but `true_base_parameters`,
which derives the truth that identification is scored against.

Coordinates: q = [theta1 (base yaw), theta2 (shoulder pitch, up positive), theta3 (elbow)], the
shoulder roll at zero (models/wam/wam_arm.sdf). With rho = l2 c2 + l3 c23 and
h = l2 s2 + l3 s23 the tip is (rho c1, rho s1, h).

The Lagrangian. Link i's inertia about its joint origin is diag(A_i, B_i, C_i) in its frame,
A_i = I_xi, B_i = I_yi + m_i r_i^2, C_i = I_zi + m_i r_i^2 (the seed's Psi). The angular
velocities in the link frames are (qd1 s2, qd1 c2, qd2) and (qd1 s23, qd1 c23, qd2 + qd3); the
elbow moves with (l2 s3 qd2, l2 c3 qd2, -l2 c2 qd1) in the forearm's frame. So

    H11 = I1 + A2 s2^2 + B2 c2^2 + A3 s23^2 + B3 c23^2 + m3 l2^2 c2^2 + 2 m3 r3 l2 c2 c23
    H22 = C2 + C3 + m3 l2^2 + 2 m3 r3 l2 c3,  H23 = C3 + m3 r3 l2 c3,  H33 = C3,  H12 = H13 = 0
    P   = g (m2 r2 s2 + m3 l2 s2 + m3 r3 s23).

With s^2 = 1 - c^2, I1, A2, B2, A3 and B3 reach H only as I1 + A2 + A3, B2 - A2 and B3 - A3: the
12-element Psi has rank 10 (col(I_z1) = col(I_x2) + col(I_y2 + m2 r2^2) = col(I_x3) +
col(I_y3 + m3 r3^2)), and the base parameters are

    beta = [I_z1 + I_x2 + I_x3, I_y2 + m2 r2^2 - I_x2, I_z2 + m2 r2^2, m2 r2, m3 r3,
            I_y3 + m3 r3^2 - I_x3, I_z3 + m3 r3^2, V1, V2, V3].

The seed's table obeys I_x2 - (I_y2 + m2 r2^2) = I_x3 - (I_y3 + m3 r3^2) = I_z1 = 0.0917: one
point of a rank-10 problem's solutions, not three measured values (and not its minimum-norm
point, which is orthogonal to the null directions and so has I_z1 = I_x2 + I_y2 + m2 r2^2 =
I_x3 + I_y3 + m3 r3^2).

Each inertial base parameter p contributes a mass-matrix basis H_p(q) and a potential P_p(q);
its regressor column is Lagrange's equation of them, H_p q_dd + (dH_p/dt) q_d - 1/2 d/dq
(q_d' H_p q_d) + dP_p/dq. The forearm's mass m3 (weighed) contributes the known column.
"""

import dataclasses

import numpy as np

from tactile_drake.arms.wam import FOREARM_LENGTH_M, FOREARM_MASS_KG, UPPER_ARM_LENGTH_M

GRAVITY_M_PER_S2 = 9.81

BASE_PARAMETER_NAMES = (
    "I_z1 + I_x2 + I_x3",
    "I_y2 + m2 r2^2 - I_x2",
    "I_z2 + m2 r2^2",
    "m2 r2",
    "m3 r3",
    "I_y3 + m3 r3^2 - I_x3",
    "I_z3 + m3 r3^2",
    "V1",
    "V2",
    "V3",
)
NUM_INERTIAL = 7  # the first seven are inertial, the last three viscous

# The seed's identified table as base parameters: a datasheet model of the arm (not of the arm
# as built here, whose forearm had to differ: arms/wam.py), for a controller that has not been
# through identification.
SEED_BASE_PARAMETERS = np.array([0.0917 + 0.3331 + 0.1939, 0.2414 - 0.3331, 0.4255, 0.7853, 0.3798, 0.1022 - 0.1939, 0.1058, 1.1643, 1.9823, 1.0211])
SEED_COULOMB_NM = np.array([1.0233, 1.4985, 0.5837])
GRAVITY_PARAMETERS = (3, 4)  # m2 r2 and m3 r3: all that gravity depends on


@dataclasses.dataclass(frozen=True)
class WamGeometry:
    """What a controller knows without identifying it: lengths (m), the weighed forearm (kg)."""

    upper_arm_length_m: float = UPPER_ARM_LENGTH_M
    forearm_length_m: float = FOREARM_LENGTH_M
    forearm_mass_kg: float = FOREARM_MASS_KG
    gravity_m_per_s2: float = GRAVITY_M_PER_S2


def tip_position_m(q, geometry: WamGeometry = WamGeometry()) -> np.ndarray:
    """The centre of the probe's cap in the world (shoulder at the origin)."""
    l2, l3 = geometry.upper_arm_length_m, geometry.forearm_length_m
    rho = l2 * np.cos(q[1]) + l3 * np.cos(q[1] + q[2])
    h = l2 * np.sin(q[1]) + l3 * np.sin(q[1] + q[2])
    return np.array([rho * np.cos(q[0]), rho * np.sin(q[0]), h])


def tip_jacobian(q, geometry: WamGeometry = WamGeometry()) -> np.ndarray:
    """d tip / d q (3 x 3)."""
    l2, l3 = geometry.upper_arm_length_m, geometry.forearm_length_m
    c1, s1 = np.cos(q[0]), np.sin(q[0])
    s2, c2, s23, c23 = np.sin(q[1]), np.cos(q[1]), np.sin(q[1] + q[2]), np.cos(q[1] + q[2])
    rho = l2 * c2 + l3 * c23
    rho_2, h_2 = -l2 * s2 - l3 * s23, l2 * c2 + l3 * c23
    rho_3, h_3 = -l3 * s23, l3 * c23
    return np.array(
        [
            [-rho * s1, rho_2 * c1, rho_3 * c1],
            [rho * c1, rho_2 * s1, rho_3 * s1],
            [0.0, h_2, h_3],
        ]
    )


def tip_bias_acceleration(q, qd, geometry: WamGeometry = WamGeometry()) -> np.ndarray:
    """J_dot q_dot: the tip's acceleration at q_dd = 0 (m/s^2)."""
    l2, l3 = geometry.upper_arm_length_m, geometry.forearm_length_m
    c1, s1 = np.cos(q[0]), np.sin(q[0])
    s2, c2, s23, c23 = np.sin(q[1]), np.cos(q[1]), np.sin(q[1] + q[2]), np.cos(q[1] + q[2])
    w1, w2, w23 = qd[0], qd[1], qd[1] + qd[2]
    rho = l2 * c2 + l3 * c23
    rho_d = -l2 * s2 * w2 - l3 * s23 * w23
    rho_dd = -l2 * c2 * w2**2 - l3 * c23 * w23**2
    h_dd = -l2 * s2 * w2**2 - l3 * s23 * w23**2
    return np.array(
        [
            rho_dd * c1 - 2.0 * rho_d * s1 * w1 - rho * c1 * w1**2,
            rho_dd * s1 + 2.0 * rho_d * c1 * w1 - rho * s1 * w1**2,
            h_dd,
        ]
    )


def _bases(q, geometry: WamGeometry):
    """Per inertial base parameter and for the known forearm mass (last): H_p (3x3),
    dH_p/dq_k (3x3x3, k last) and dP_p/dq (3)."""
    l2, g, m3 = geometry.upper_arm_length_m, geometry.gravity_m_per_s2, geometry.forearm_mass_kg
    s2, c2, s3, c3 = np.sin(q[1]), np.cos(q[1]), np.sin(q[2]), np.cos(q[2])
    s23, c23 = np.sin(q[1] + q[2]), np.cos(q[1] + q[2])
    count = NUM_INERTIAL + 1
    H = np.zeros((count, 3, 3))
    dH = np.zeros((count, 3, 3, 3))
    dP = np.zeros((count, 3))
    # beta1 = I_z1 + I_x2 + I_x3: the yaw inertia's constant part.
    H[0, 0, 0] = 1.0
    # beta2 = B2 - A2: c2^2 of the yaw inertia.
    H[1, 0, 0] = c2**2
    dH[1, 0, 0, 1] = -2.0 * c2 * s2
    # beta3 = C2: the pitch inertia.
    H[2, 1, 1] = 1.0
    # beta4 = m2 r2: the upper arm's weight.
    dP[3] = [0.0, g * c2, 0.0]
    # beta5 = m3 r3: the forearm's centre off the elbow, in inertia and weight.
    H[4, 0, 0] = 2.0 * l2 * c2 * c23
    dH[4, 0, 0, 1] = -2.0 * l2 * np.sin(2.0 * q[1] + q[2])
    dH[4, 0, 0, 2] = -2.0 * l2 * c2 * s23
    H[4, 1, 1] = 2.0 * l2 * c3
    H[4, 1, 2] = H[4, 2, 1] = l2 * c3
    dH[4, 1, 1, 2] = -2.0 * l2 * s3
    dH[4, 1, 2, 2] = dH[4, 2, 1, 2] = -l2 * s3
    dP[4] = [0.0, g * c23, g * c23]
    # beta6 = B3 - A3: c23^2 of the yaw inertia.
    H[5, 0, 0] = c23**2
    dH[5, 0, 0, 1] = dH[5, 0, 0, 2] = -2.0 * c23 * s23
    # beta7 = C3: the forearm's inertia about the elbow.
    H[6, 1:, 1:] = 1.0
    # Known: the forearm's mass m3 at the elbow, l2 from the shoulder.
    H[7, 0, 0] = m3 * l2**2 * c2**2
    dH[7, 0, 0, 1] = -2.0 * m3 * l2**2 * c2 * s2
    H[7, 1, 1] = m3 * l2**2
    dP[7] = [0.0, g * m3 * l2 * c2, 0.0]
    return H, dH, dP


def _lagrange_columns(q, qd, qdd, geometry: WamGeometry) -> np.ndarray:
    """3 x 8: each basis's torque H_p qdd + dH_p/dt qd - 1/2 d(qd' H_p qd)/dq + dP_p/dq."""
    H, dH, dP = _bases(np.asarray(q, float), geometry)
    qd, qdd = np.asarray(qd, float), np.asarray(qdd, float)
    Hdot = dH @ qd  # (p, 3, 3): sum_k dH/dq_k qd_k
    centrifugal = 0.5 * np.einsum("i,pijk,j->pk", qd, dH, qd)
    columns = H @ qdd + Hdot @ qd - centrifugal + dP
    return columns.T


def regressor(q, qd, qdd, geometry: WamGeometry = WamGeometry()):
    """Seed eq. (3.7) for the base parameters: (lambda, known) with the joint torques
    tau = lambda @ beta + known, lambda 3 x 10 (the viscous columns V_i qd_i last) and `known`
    the weighed forearm mass's part. Coulomb friction is not in it."""
    columns = _lagrange_columns(q, qd, qdd, geometry)
    lam = np.zeros((3, len(BASE_PARAMETER_NAMES)))
    lam[:, :NUM_INERTIAL] = columns[:, :NUM_INERTIAL]
    lam[:, NUM_INERTIAL:] = np.diag(qd)
    return lam, columns[:, NUM_INERTIAL]


@dataclasses.dataclass(frozen=True)
class WamModel:
    """A rigid-body model of the arm from its base parameters (identified or true): the terms of
    seed eq. (3.4) without friction, in closed form (the H, P of the module docstring and their
    Christoffel symbols; tests/test_minimum_impedance.py holds them against Drake and against the
    regressor). The viscous entries of `beta` are not used here."""

    beta: np.ndarray
    geometry: WamGeometry = WamGeometry()

    def terms(self, q, qd):
        """(H(q), C(q, qd) qd, G(q)), N m and kg m^2."""
        b1, b2, b3, b4, b5, b6, b7 = self.beta[:NUM_INERTIAL]
        l2, g, m3 = self.geometry.upper_arm_length_m, self.geometry.gravity_m_per_s2, self.geometry.forearm_mass_kg
        s2, c2, s3, c3 = np.sin(q[1]), np.cos(q[1]), np.sin(q[2]), np.cos(q[2])
        s23, c23 = np.sin(q[1] + q[2]), np.cos(q[1] + q[2])
        k = m3 * l2**2
        H = np.zeros((3, 3))
        H[0, 0] = b1 + (b2 + k) * c2**2 + b6 * c23**2 + 2.0 * b5 * l2 * c2 * c23
        H[1, 1] = b3 + b7 + k + 2.0 * b5 * l2 * c3
        H[1, 2] = H[2, 1] = b7 + b5 * l2 * c3
        H[2, 2] = b7
        # The partial derivatives that are not zero (H depends on q2 and q3 only).
        h11_2 = -2.0 * (b2 + k) * c2 * s2 - 2.0 * b6 * c23 * s23 - 2.0 * b5 * l2 * np.sin(2.0 * q[1] + q[2])
        h11_3 = -2.0 * b6 * c23 * s23 - 2.0 * b5 * l2 * c2 * s23
        h22_3 = -2.0 * b5 * l2 * s3
        h23_3 = -b5 * l2 * s3
        w1, w2, w3 = qd
        Cqd = np.array(
            [
                w1 * (h11_2 * w2 + h11_3 * w3),
                h22_3 * w2 * w3 + h23_3 * w3**2 - 0.5 * h11_2 * w1**2,
                -0.5 * h11_3 * w1**2 - 0.5 * h22_3 * w2**2,
            ]
        )
        G = np.array([0.0, g * ((b4 + m3 * l2) * c2 + b5 * c23), g * b5 * c23])
        return H, Cqd, G

    def gravity_nm(self, q) -> np.ndarray:
        """G(q): the torque that holds the arm still."""
        return self.terms(q, np.zeros(3))[2]

    def coriolis_nm(self, q, qd) -> np.ndarray:
        """C(q, qd) qd."""
        return self.terms(q, qd)[1]

    def mass_matrix(self, q) -> np.ndarray:
        """H(q)."""
        return self.terms(q, np.zeros(3))[0]


def true_base_parameters(plant, context, instance) -> np.ndarray:
    """The ten base parameters of the arm as built, from the plant's bodies and joint damping:
    the truth that identification is scored against (scores and tests only)."""
    from tactile_drake.arms.wam import WAM

    def inertia_about_origin(body_name):
        body = plant.GetBodyByName(body_name, instance)
        M = body.CalcSpatialInertiaInBodyFrame(context)
        return M.get_mass(), M.get_com(), M.CalcRotationalInertia().CopyToFullMatrix3()

    _, _, I1 = inertia_about_origin("wam_link1")
    _, _, Is = inertia_about_origin("wam_shoulder")
    m2, c2, I2 = inertia_about_origin("wam_upper_arm")
    m3, c3, I3 = inertia_about_origin("wam_forearm")
    # The massless shoulder housing turns with the yaw and the pitch; with the roll locked it
    # is part of the upper arm.
    I2 = I2 + Is
    damping = [plant.GetJointByName(WAM.joint_names[i], instance).default_damping() for i in (0, 1, 3)]
    # Link 1's frame has z on the yaw axis; links 2 and 3 have x along the link.
    return np.array(
        [
            I1[2, 2] + I2[0, 0] + I3[0, 0],
            I2[1, 1] - I2[0, 0],
            I2[2, 2],
            m2 * c2[0],
            m3 * c3[0],
            I3[1, 1] - I3[0, 0],
            I3[2, 2],
            *damping,
        ]
    )
