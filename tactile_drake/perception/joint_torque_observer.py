"""The base of the momentum observer (`momentum_observer.py`), a Python system on an elastic-joint
arm: the motor encoders and the torque sensors as input ports, the link angles behind the springs
and the model gravity torque at them, the sensors' tare, and per-joint contact flags with
hysteresis on the external-torque estimate. (The gravity observer is Drake's C++ now and uses the
same plain functions of `contact_detection.py` directly.)"""

from tactile_drake.base.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.contact_detection import hysteresis_flags, link_angles_from_spring, tare_samples, update_tare


class JointTorqueObserver(DiscreteBlocksSystem):
    """Base of the observers that read an elastic arm's motor encoders and torque sensors.

    Input ports:
        motor_angles_rad: the motor encoders.
        measured_torque_nm: the torque sensors.

    A subclass declares its state blocks, among them "tare" (n) and "tare_count" (1) for
    `_update_tare`, and its outputs.
    """

    def __init__(self, arm_model: ArmModel, detection, period_s: float):
        """`detection`: the contact flags' thresholds (a `gravity_observer.DetectionParams`)."""
        super().__init__()
        arm = arm_model.arm
        n = arm.num_joints
        self._model = arm_model
        self._k_s = arm.params.spring_stiffness_nm_per_rad
        self._detection = detection
        self._period_s = period_s
        self._tare_samples = tare_samples(period_s)
        self._angles_port = self.DeclareVectorInputPort("motor_angles_rad", n)
        self._torque_port = self.DeclareVectorInputPort("measured_torque_nm", n)

    def _read_sensors(self, context):
        """(the measured torques, the link angles behind the springs theta_m - tau / k_s, the model
        gravity torque at those angles)."""
        torque = self._torque_port.Eval(context)
        link = link_angles_from_spring(self._angles_port.Eval(context), torque, self._k_s)
        return torque, link, self._model.torque_nm(link)

    def _update_tare(self, x: dict, offset) -> None:
        """The blocks `x`'s tare, the running mean of the sensors' `offset` from the model over the
        samples of the first TARE_S (`update_tare`), moved on one sample."""
        tare, count = update_tare(x["tare"], int(x["tare_count"][0]), offset, self._tare_samples)
        x.update(tare=tare, tare_count=float(count))

    def _contact_flags(self, flags, external_torque_nm):
        """Each joint's contact flag after `flags`, with hysteresis on |external torque|."""
        d = self._detection
        return hysteresis_flags(flags, external_torque_nm, d.on_threshold_nm, d.off_ratio * d.on_threshold_nm)
