"""Watches the sensors for a fault, from what a controller has: encoders, torques, its commands."""

import numpy as np

from tactile_drake.arms import arm_description
from tactile_drake.arms.parse import arm_model_plant
from tactile_drake.base.discrete_blocks import DiscreteBlocksSystem
from tactile_drake.hardware.sensor_faults import fault_code
from tactile_drake.hardware.sensor_model import TorqueSensorModel
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.fault_detection import STATE_SIZES, FaultDetectionParams, detect_step, detection_limits, initial_state


def motor_inertia_and_damping(arm_name: str):
    """The motors' reflected inertia (kg m^2) and the drives' viscous friction (N m s/rad), per
    joint, from the arm's model file."""
    plant, instance = arm_model_plant(arm_name)
    motors = [plant.GetJointByName(name + "_motor", instance) for name in arm_description(arm_name).joint_names]
    mass = plant.CalcMassMatrix(plant.CreateDefaultContext())
    inertia = np.array([mass[j.velocity_start(), j.velocity_start()] for j in motors])
    return inertia, np.array([j.default_damping() for j in motors])


def fault_detection_params(arm_model: ArmModel, sensor: TorqueSensorModel, period_s: float) -> FaultDetectionParams:
    """The monitor's knowledge of an elastic arm: its sensors' ratings (`sensor`), its motors'
    inertia, friction, limits and position loop (the arm's description and model file)."""
    arm = arm_model.arm
    params, gains = arm.params, arm.description.default_gains
    inertia, damping = motor_inertia_and_damping(arm.name)
    full_scale = np.asarray(sensor.full_scale_nm, dtype=float)
    return FaultDetectionParams(
        full_scale_nm=full_scale,
        noise_nm=sensor.noise_fraction * full_scale,
        resolution_nm=sensor.resolution_nm(),
        nonlinearity_nm=sensor.nonlinearity_fraction * full_scale,
        rotor_inertia_kg_m2=inertia,
        motor_damping_nm_s_per_rad=damping,
        coulomb_friction_nm=params.coulomb_friction_nm,
        friction_velocity_rad_per_s=params.friction_velocity_rad_per_s,
        motor_torque_limit_nm=params.motor_torque_limit_nm,
        motor_stiffness_nm_per_rad=gains.motor_stiffness_nm_per_rad,
        encoder_resolution_rad=params.motor_encoder_resolution_rad,
        period_s=period_s,
    )


class FaultMonitor(DiscreteBlocksSystem):
    """The sensor fault monitor of an elastic-joint arm: every sample it checks each
    joint's torque reading and motor encoder for the signatures of a broken channel and against
    the motor's own dynamics under its command (`tactile_drake/perception/fault_detection.py`), and latches
    the first fault it sees: its kind, its joint and when. It sees only what a real controller
    has: the encoders' angles, the measured torques and the controller's motor commands (and the
    arm's model, for the gravity torque) - never the plant, its contacts or the injected fault.

    Python: its diagnosis tries seven kinds of evidence at each joint in order, over running
    counts and shares. As a C++ SymbolicVectorSystem (about half a microsecond a tick for each
    state element, measured, before its expressions' own cost) its 60 state elements and that
    chain would save little of its cost and none of its clarity.

    Input ports:
        motor_angles_rad: the motor encoders, rad.
        measured_torque_nm: the torque sensors, N m.
        motor_torque_command_nm: the controller's motor torque commands, N m.
    Output ports:
        fault: 1 once a fault is detected (latched), else 0; for the controllers' safe stop.
        fault_kind: the fault's code (`sensor_faults.fault_code`: 1 + its index in FAULT_KINDS),
            0 none.
        fault_joint: the joint it was seen on, -1 none.
        fault_time_s: when it was first seen, s; -1 none.
    """

    def __init__(self, arm_model: ArmModel, params: FaultDetectionParams):
        super().__init__()
        n = arm_model.arm.num_joints
        self._model = arm_model
        self._params = params
        self._limits = detection_limits(params)
        self._angles_port = self.DeclareVectorInputPort("motor_angles_rad", n)
        self._torque_port = self.DeclareVectorInputPort("measured_torque_nm", n)
        self._command_port = self.DeclareVectorInputPort("motor_torque_command_nm", n)
        self._state_names = tuple(STATE_SIZES)
        sizes = {name: len(value) for name, value in initial_state(n, self._limits).items()}
        sizes.update(fault=1, fault_kind=1, fault_joint=1, fault_time_s=1)
        initial = initial_state(n, self._limits)
        initial.update(fault_joint=-1.0, fault_time_s=-1.0)
        self._declare_blocks(sizes, initial=initial, outputs={name: name for name in ("fault", "fault_kind", "fault_joint", "fault_time_s")})
        self.DeclarePeriodicDiscreteUpdateEvent(params.period_s, 0.0, self._update)

    def _update(self, context, discrete_state):
        x = self._read_blocks(context)
        if x["fault"][0]:
            return  # latched: the first fault is the one reported
        angles = self._angles_port.Eval(context)
        state = {name: x[name].tolist() for name in self._state_names}
        seen = detect_step(
            state, angles, self._torque_port.Eval(context), self._command_port.Eval(context), lambda: self._model.torque_nm(angles), self._params, self._limits
        )
        if seen is not None:
            kind, joint = seen
            state.update(fault=1.0, fault_kind=float(fault_code(kind)), fault_joint=float(joint), fault_time_s=context.get_time())
        self._write_blocks(discrete_state, state)
