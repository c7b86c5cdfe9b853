"""What the elastic arm's joint-space controllers share as systems: the motor position loop and
the safe stop's soft hold, closed on the motor encoders' input ports with the arm's gains. The
plain math of both is `tactile_drake.control.motor_loops`."""

from tactile_drake.base.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.control.motor_loops import motor_pd_torque_nm, safe_hold_torque_nm


class MotorLoopController(DiscreteBlocksSystem):
    """Base of the controllers that command the motors through their position loops.

    A subclass sets `_gains` (the arm's `MotorLoopGains`) and declares the input ports
    `_angles_port` (motor_angles_rad) and `_rates_port` (motor_velocities_rad_per_s), in the order
    its ports have."""

    def _motor_command(self, context, reference_rad, feedforward_nm, angles_rad=None):
        """The motor position loop toward `reference_rad` with the gains' stiffness and damping and
        `feedforward_nm` (the model gravity torque); `angles_rad` the motor angles where the caller
        has read them already."""
        angles = self._angles_port.Eval(context) if angles_rad is None else angles_rad
        return motor_pd_torque_nm(
            reference_rad,
            angles,
            self._rates_port.Eval(context),
            self._gains.motor_stiffness_nm_per_rad,
            self._gains.motor_damping_nm_s_per_rad,
            feedforward_nm,
        )

    def _safe_hold_command(self, context, hold_rad, angles_rad, stiffness_nm_per_rad, gravity_torque_nm):
        """The safe stop's command (`safe_hold_torque_nm`): the motors at `angles_rad` held at
        `hold_rad` by `stiffness_nm_per_rad` and the gains' damping, gravity fed forward."""
        return safe_hold_torque_nm(
            hold_rad, angles_rad, self._rates_port.Eval(context), stiffness_nm_per_rad, self._gains.motor_damping_nm_s_per_rad, gravity_torque_nm
        )
