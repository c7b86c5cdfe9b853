"""A controller's own model of a rigid planar arm (seed 002): a MultibodyPlant parsed from the
same model file as the simulated arm, never the simulation's plant or its context. At joint
angles and rates that the controller reads from its encoders it gives the tip point, J, h = J' q',
H, H' (exactly, by automatic differentiation along q'), n and the sensor frame's orientation."""

import dataclasses

import numpy as np
from pydrake.autodiffutils import AutoDiffXd, ExtractGradient, InitializeAutoDiff
from pydrake.multibody.tree import JacobianWrtVariable

from tactile_drake.arms.parse import arm_model_plant
from tactile_drake.arms.planar3 import SENSOR_TO_TIP_M, TIP_BODY
from tactile_drake.arms.rigid import rigid_arm

# The tip point (the tip sphere's centre) in the tip body's (the sensor's) frame, m.
P_TIP_S = np.array([SENSOR_TO_TIP_M, 0.0, 0.0])


@dataclasses.dataclass(frozen=True)
class PlanarArmTerms:
    """The model's terms at one (q, q'), in the plane (x, y) of the arm."""

    tip_m: np.ndarray  # (2,) tip point in the world, m
    tip_velocity_m_per_s: np.ndarray  # (2,) J q'
    J: np.ndarray  # (2, n) translational Jacobian of the tip point
    h: np.ndarray  # (2,) J' q', m/s^2
    H: np.ndarray  # (n, n) joint-space inertia, kg m^2
    H_dot: np.ndarray  # (n, n) dH/dt along q'
    n: np.ndarray  # (n,) Coriolis, centrifugal and gravity torque (H q'' + n = tau - J^T f), N m
    R_WS: np.ndarray  # (3, 3) orientation of the wrist sensor's frame in the world


class PlanarArmModel:
    """The model of the planar arm `arm_name` (in the world's x-y plane, joints about +z).

    Args:
        arm_name: the arm of `tactile_drake.arms` to parse (its model file).
        mass_error: a model error, the fraction by which each moving link's mass is off, base to
            tip (+0.1: 10 % heavier), its centre of mass and unit inertia kept (a density error);
            empty for the model file's. Bodies welded to a link (the tip) keep theirs. (The same
            fraction on every link scales H nearly as a whole, which hardly moves the null space
            that W = H weights.)
    """

    def __init__(self, arm_name: str = "planar3", mass_error=()):
        plant, instance = arm_model_plant(arm_name)
        self._plant = plant
        self._arm = rigid_arm(plant, instance)
        self._context = plant.CreateDefaultContext()
        self._tip = plant.GetBodyByName(TIP_BODY, instance)
        self._plant_ad = plant.ToAutoDiffXd()
        self._context_ad = self._plant_ad.CreateDefaultContext()
        self._n = plant.num_velocities()
        links = [plant.get_joint(index).child_body() for index in plant.GetJointIndices(instance) if plant.get_joint(index).num_velocities() > 0]
        if len(mass_error) not in (0, len(links)):
            raise ValueError(f"mass_error: one fraction per moving link ({len(links)}), got {len(mass_error)}")
        for body, error in zip(links, mass_error):
            mass = (1.0 + error) * body.default_mass()
            body.SetMass(self._context, mass)
            self._plant_ad.get_body(body.index()).SetMass(self._context_ad, AutoDiffXd(mass))

    @property
    def arm(self):
        return self._arm

    @property
    def num_joints(self) -> int:
        return self._n

    def terms(self, q_rad, v_rad_per_s) -> PlanarArmTerms:
        """Every term at joint angles `q_rad` and rates `v_rad_per_s`."""
        plant, context, frame, world = self._plant, self._context, self._tip.body_frame(), self._plant.world_frame()
        q, v = np.asarray(q_rad, dtype=float), np.asarray(v_rad_per_s, dtype=float)
        plant.SetPositions(context, q)
        plant.SetVelocities(context, v)
        X_WS = plant.EvalBodyPoseInWorld(context, self._tip)
        J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, frame, P_TIP_S, world, world)[:2]
        h = plant.CalcBiasTranslationalAcceleration(context, JacobianWrtVariable.kV, frame, P_TIP_S, world, world)[:2, 0]
        H = plant.CalcMassMatrix(context)
        # n = C(q, q') q' - tau_g (the bias term less the generalized gravity forces).
        n = plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context)
        return PlanarArmTerms(
            tip_m=X_WS.multiply(P_TIP_S)[:2],
            tip_velocity_m_per_s=J @ v,
            J=J,
            h=h,
            H=H,
            H_dot=self.mass_matrix_rate(q, v),
            n=n,
            R_WS=X_WS.rotation().matrix(),
        )

    def mass_matrix_rate(self, q_rad, v_rad_per_s) -> np.ndarray:
        """H' = sum_k dH/dq_k q_k': the mass matrix of the model in AutoDiffXd, q seeded with the
        single derivative direction q'."""
        q = InitializeAutoDiff(np.asarray(q_rad, dtype=float), np.asarray(v_rad_per_s, dtype=float).reshape(-1, 1))
        self._plant_ad.SetPositions(self._context_ad, q.reshape(-1))
        H = self._plant_ad.CalcMassMatrix(self._context_ad)
        return ExtractGradient(H.reshape(-1)).reshape(self._n, self._n)

    def tip_and_jacobian(self, q_rad):
        """(tip point (2,), J (2 x n)) at `q_rad`, at rest."""
        terms = self.terms(q_rad, np.zeros(self._n))
        return terms.tip_m, terms.J
