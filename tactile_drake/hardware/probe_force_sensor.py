"""Seed 001's force sensor: the six-axis force/torque sensor on the end of the WAM that carries the
probe's cap (an ATI Gamma, dual gain 130/10 and 32/2.5), which "measures contact forces to
quantify performance" and is "not used in the servo loop"; its force plots are "filtered at
100 Hz". What it reads is the plant's reaction force at the weld between the forearm and the
cap (`WristForceTorqueSensor`), with the sensor's noise, its resolution (quantisation) and its
range (saturation), and the seed's 100 Hz low-pass, a 2nd-order Butterworth, here a discrete
`LinearSystem` (Drake's C++) sampling at the sensors' rate. The quantisation stays in the Python
sensor, which reads the plant's reaction forces anyway: a stateless SymbolicVectorSystem (as the
torque sensors' reading is) aborts Drake 1.58's simulator in a diagram with continuous state
(`SymbolicVectorSystem::DoCalcTimeDerivatives` demands dynamics), which the stock
InverseDynamicsController's integrator gives this task.

The rating (`GAMMA_130_10`) is ATI's datasheet for the Gamma SI-130-10 on a 16-bit acquisition:
ranges 130 N (x, y) and 400 N (z), 10 N m; resolutions 1/40 N (x, y), 1/20 N (z), 1/800 N m. The
noise is one count's standard deviation (ATI quotes the resolution as the noise-limited step).
These are the datasheet's figures as known here, not checked against a copy of it; a
third-party table lists the dual gain's other half, the SI-32-2.5, at 6.25 mN (1/160 N), the
figure known here for it.

The sensor's own stiffness (ATI's, known here likewise: 1.8e7 N/m along z, 9.1e6 N/m across) is
not simulated: the weld is rigid. Hand-worked, against the acrylic cap (radius 30 mm) striking
the hard block with 4.17 kg at 0.098 m/s, the Hertz contact's stiffness at its peak is
1.5 F / delta = 1.5 x 313 N / 160 um = 2.9e6 N/m, so the sensor in series makes the contact 14 %
softer and the impact's peak (about sqrt(k m) v) 7 % lower; against the library's wood
(8.6 kN/m) it changes nothing measurable.
"""

import dataclasses
from typing import NamedTuple

import numpy as np
from pydrake.common import RandomDistribution
from pydrake.systems.primitives import LinearSystem, RandomSource
from scipy.signal import butter, tf2ss

from tactile_drake.hardware.force_torque_sensor import WristForceTorqueSensor

# The seed's force plots: "filtered at 100 Hz".
SEED_FILTER_HZ = 100.0


@dataclasses.dataclass(frozen=True)
class ForceSensorRating:
    """A six-axis sensor's force channels (x, y, z in its frame)."""

    range_n: tuple  # the largest force each channel reads, N
    resolution_n: tuple  # each channel's step, N
    noise_n: tuple  # each channel's standard deviation, N
    torque_noise_nm: float  # the torque channels' standard deviation, N m


GAMMA_130_10 = ForceSensorRating(range_n=(130.0, 130.0, 400.0), resolution_n=(1 / 40, 1 / 40, 1 / 20), noise_n=(1 / 40, 1 / 40, 1 / 20), torque_noise_nm=1 / 800)


def butterworth_state_space(cutoff_hz: float, period_s: float, channels: int):
    """(A, B, C, D) of a discrete 2nd-order Butterworth low-pass at `cutoff_hz`, sampled every
    `period_s`, on each of `channels` independent channels (block-diagonal): scipy's bilinear
    design (its transfer function's controllable form), x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k]. Its gain at zero frequency is 1."""
    A, B, C, D = tf2ss(*butter(2, cutoff_hz, fs=1.0 / period_s))
    eye = np.eye(channels)
    return np.kron(eye, A), np.kron(eye, B), np.kron(eye, C), np.kron(eye, D)


def held_output_form(A, B, C, D):
    """The same filter with its output kept in its state: z = [x; y], z[k+1] = [A x[k] + B u[k];
    C x[k] + D u[k]], read as y. A logger publishes after the tick's update, when a plain
    LinearSystem's output C x + D u already holds the next state (a sample early); this one's
    holds the filtered sample k from the update at t_k to the next."""
    n, m = A.shape[0], C.shape[0]
    A_z = np.block([[A, np.zeros((n, m))], [C, np.zeros((m, m))]])
    B_z = np.vstack([B, D])
    C_z = np.hstack([np.zeros((m, n)), np.eye(m)])
    return A_z, B_z, C_z, np.zeros((m, B.shape[1]))


class ProbeForceSensorPorts(NamedTuple):
    reading_S_n: object  # OutputPort: the sensor's force reading (sensor frame, on the environment), N
    filtered_S_n: object  # OutputPort: the reading through the 100 Hz Butterworth, N


def add_probe_force_sensor(builder, plant, joint_index, rating: ForceSensorRating = GAMMA_130_10, period_s: float = 0.001, cutoff_hz: float = SEED_FILTER_HZ) -> ProbeForceSensorPorts:
    """The probe's force sensor in `builder`, reading the plant's reaction force at the weld
    `joint_index`: the weld's force on the cap with white noise (`WristForceTorqueSensor`, fed by
    a Gaussian RandomSource every `period_s`), quantised and saturated, and that reading through
    the Butterworth at `cutoff_hz`
    (`butterworth_state_space` in `held_output_form`, a discrete LinearSystem every `period_s`)."""
    sensor = builder.AddNamedSystem("probe_force_sensor", WristForceTorqueSensor(plant, joint_index, rating.noise_n, rating.torque_noise_nm, rating.resolution_n, rating.range_n))
    noise = builder.AddNamedSystem("probe_force_sensor_noise", RandomSource(RandomDistribution.kGaussian, 6, period_s))
    low_pass = builder.AddNamedSystem("probe_force_filter", LinearSystem(*held_output_form(*butterworth_state_space(cutoff_hz, period_s, 3)), period_s))
    builder.Connect(plant.get_reaction_forces_output_port(), sensor.GetInputPort("reaction_forces"))
    builder.Connect(noise.get_output_port(0), sensor.GetInputPort("noise"))
    builder.Connect(sensor.GetOutputPort("force_S_n"), low_pass.get_input_port())
    return ProbeForceSensorPorts(sensor.GetOutputPort("force_S_n"), low_pass.get_output_port())
