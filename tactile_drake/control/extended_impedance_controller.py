"""The extended impedance controllers of seed 002 (Oh, Chung and Youm) as sampled Drake systems:
the inertially decoupled impedance controller (IDIC, eqs. 28-29, W = H), the general law
(eq. 23, full Lambda_E, any W) and a plain operational-space impedance controller without
null-space control. The math is in `tactile_drake.control.extended_impedance_law` (the laws) and
`tactile_drake.control.redundancy` (the decomposition)."""

import dataclasses

import numpy as np

from tactile_drake.base.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.control.extended_impedance_law import (
    IDIC,
    INERTIA,
    LAWS,
    WEIGHTINGS,
    diagnostics_layout,
    impedance_command,
)
from tactile_drake.control.rigid_arm_model import PlanarArmModel


@dataclasses.dataclass(frozen=True)
class ImpedanceGains:
    """The seed's gains (eq. 30 and section 5)."""

    alpha: float = 0.8  # force scaling factor
    damping_n_s_per_m: float = 60.0  # B_d = this times I_2
    stiffness_n_per_m: float = 900.0  # K_d = this times I_2
    kappa: float = 100.0  # null-motion gain: x_Nd' = kappa Lambda_N^-1 V^T grad m
    beta_n_per_s: float = 20.0  # null velocity gain: B_N = beta_N Lambda_N
    # The general law's desired tip inertia m_d (eq. 22: M_Ed = diag(m_d I_2, Lambda_N)), kg;
    # None: the arm's own, M_Ed = Lambda_E (eq. 23).
    tip_mass_kg: float | None = None


class ExtendedImpedanceController(DiscreteBlocksSystem):
    """A planar redundant arm's tip impedance and self-motion (any n > 2 joints: r = n - 2 degrees of
    redundancy for the 2-D tip task), sampled every `period_s` and held.

    At each sample it reads the encoders and the wrist sensor, evaluates its own model of the arm
    (`PlanarArmModel`, parsed from the arm's model file) and computes the law's torque
    (`extended_impedance_law.impedance_command`), which it holds until the next sample. A discrete plant
    updating at the same instant still steps once with the previous torque: a computation delay
    of one plant step (40 us, 1 % of the seed's period).

    Args:
        model: the controller's model of the arm.
        law: "idic" (eqs. 28-29, W = H), "general" (eq. 23 with weighting W, or eq. 22 with
            the gains' `tip_mass_kg`) or
            "operational_space" (no null-space control).
        weighting: "inertia" (W = H) or "identity" (W = I).
        gains: ImpedanceGains.
        period_s: the sample period (the seed's 250 Hz: 0.004 s).

    Input ports:
        joint_angles_rad, joint_velocities_rad_per_s: the encoders (rad, rad/s).
        force_S_n: the wrist sensor's force on the environment, sensor frame (N).
        tip_desired: [x_d (m), x_d' (m/s), x_d'' (m/s^2)], 2 each.
    Output ports:
        joint_torque_nm: the held torque command (N m).
        diagnostics: the sample's figures, laid out by `extended_impedance_law.diagnostics_layout`
            for the arm's r = n - 2 degrees of redundancy.
    """

    def __init__(self, model: PlanarArmModel, law: str = IDIC, weighting: str = INERTIA, gains: ImpedanceGains = ImpedanceGains(), period_s: float = 0.004):
        super().__init__()
        if law not in LAWS or weighting not in WEIGHTINGS:
            raise ValueError(f"law {law!r} / weighting {weighting!r}: expected one of {LAWS} / {WEIGHTINGS}")
        self._model, self._law, self._weighting = model, law, weighting
        self._gains = gains
        n = model.num_joints
        self._B_d = gains.damping_n_s_per_m * np.eye(2)
        self._K_d = gains.stiffness_n_per_m * np.eye(2)
        self._q_port = self.DeclareVectorInputPort("joint_angles_rad", n)
        self._v_port = self.DeclareVectorInputPort("joint_velocities_rad_per_s", n)
        self._force_port = self.DeclareVectorInputPort("force_S_n", 3)
        self._desired_port = self.DeclareVectorInputPort("tip_desired", 6)
        self._declare_blocks({"torque": n, "diagnostics": diagnostics_layout(n - 2).size}, outputs={"joint_torque_nm": "torque", "diagnostics": "diagnostics"})
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        # The first sample at initialization too, so that the held torque and the diagnostics
        # are the law's from t = 0 on.
        self.DeclareInitializationDiscreteUpdateEvent(self._update)

    def _update(self, context, discrete_state):
        q, v = self._q_port.Eval(context), self._v_port.Eval(context)
        desired = self._desired_port.Eval(context)
        terms = self._model.terms(q, v)
        f_W = (terms.R_WS @ self._force_port.Eval(context))[:2]
        g = self._gains
        tau, diagnostics = impedance_command(
            terms, v, desired[0:2], desired[2:4], desired[4:6], f_W, self._law, self._weighting,
            g.alpha, self._B_d, self._K_d, g.kappa, g.beta_n_per_s, g.tip_mass_kg,
        )
        self._write_blocks(discrete_state, {"torque": tau, "diagnostics": diagnostics})
