"""The model gravity torque of an arm: what its torque sensors carry when nothing else loads it.

Seed 000 eq. (1) writes it for the planar case (joints 1 and 4) as

    tau_g1 = m2 g (L_M4 sin(theta1 + theta4) + L1 sin(theta1)) + m1 g L_M2 sin(theta1)
    tau_g4 = m2 g L_M4 sin(theta1 + theta4)

(the OCR'd text has L2 in the first line; the lever of the forearm's weight about the shoulder is
the upper arm's length L1, as the figure shows). In general it comes from a model plant by Drake's
Newton-Euler gravity forces, which `planar_gravity_torque_nm` is tested against.
"""

import numpy as np
from pydrake.multibody.plant import MultibodyPlant

from tactile_drake.arms import add_arm, elastic_arm, set_arm_angles


def planar_gravity_torque_nm(theta1, theta4, m1, m2, l1, l_m2, l_m4, g=9.81):
    """Seed 000 eq. (1), with the shoulder lever of the forearm's weight corrected to L1."""
    tau4 = m2 * g * l_m4 * np.sin(theta1 + theta4)
    tau1 = m2 * g * (l_m4 * np.sin(theta1 + theta4) + l1 * np.sin(theta1)) + m1 * g * l_m2 * np.sin(
        theta1
    )
    return tau1, tau4


class GravityModel:
    """The link-side gravity torque of a model of the arm, the torque its spring members carry.

    Args:
        arm_name: which arm to model.
        mass_scale: multiplies every link's mass (an identified model's error); 1 is exact.
    """

    def __init__(self, arm_name: str = "tsetserukou", mass_scale: float = 1.0):
        plant = MultibodyPlant(0.0)
        instance = add_arm(plant, arm_name)
        plant.Finalize()
        self._plant = plant
        self._arm = elastic_arm(plant, instance)
        self._context = plant.CreateDefaultContext()
        if mass_scale != 1.0:
            for index in plant.GetBodyIndices(instance):
                body = plant.get_body(index)
                body.SetMass(self._context, body.get_mass(self._context) * mass_scale)

    def torque_nm(self, link_angles_rad) -> np.ndarray:
        """The torque each joint's sensor carries to hold the links still at these angles."""
        set_arm_angles(self._plant, self._context, self._arm, link_angles_rad)
        # Drake's tau_g is the generalized force of gravity; the spring must supply -tau_g.
        return -self._plant.CalcGravityGeneralizedForces(self._context)[self._arm.link_v]
