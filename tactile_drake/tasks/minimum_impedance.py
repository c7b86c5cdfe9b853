"""The `minimum_impedance` task (seed 001, Desai and Howe): the WAM follows a tip target under
minimum impedance control (eq. 3.6) on its identified model, or under a stiff controller a Drake
user would pick; in free space (the sinusoid and the quadrant of Fig. 3) or probing a wooden
block it does not know about (Figs. 5-6). Its diagram, the identification it runs first, its
summary and its plots."""

from pathlib import Path

import numpy as np
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Multiplexer
from scipy.signal import butter, lfilter

from tactile_drake.arms.parse import arm_model_plant
from tactile_drake.arms.wam import ACTIVE_JOINTS, COULOMB_FRICTION_NM, VISCOUS_FRICTION_NM_S_PER_RAD
from tactile_drake.base.plotting import pyplot
from tactile_drake.control.minimum_impedance_controller import (
    COMPONENTS,
    JointPdGravity,
    JointReference,
    MinimumImpedanceController,
    task_space_reference,
)
from tactile_drake.control.minimum_impedance_law import FrictionModel, inverse_kinematics_rad, law_gains
from tactile_drake.control.wam_dynamics import (
    BASE_PARAMETER_NAMES,
    GRAVITY_PARAMETERS,
    NUM_INERTIAL,
    SEED_BASE_PARAMETERS,
    SEED_COULOMB_NM,
    WamGeometry,
    WamModel,
    tip_position_m,
    true_base_parameters,
)
from tactile_drake.control.wam_trajectories import Probing, Quadrant, Sinusoid
from tactile_drake.core.scenario import Scenario
from tactile_drake.core.scoring import at_first, base_summary, true_force_n
from tactile_drake.core.station import Station, built_station, log_ports
from tactile_drake.core.wam_station import add_wam_plant, connect_actuation, set_wam_start
from tactile_drake.hardware.probe_force_sensor import SEED_FILTER_HZ, add_probe_force_sensor
from tactile_drake.identification.regression import relative_errors
from tactile_drake.identification.wam_experiments import identify
from tactile_drake.tasks import Task
from tactile_drake.tasks.minimum_impedance_spec import MinimumImpedanceSpec, check_minimum_impedance_spec

FORCE_FILTER_HZ = SEED_FILTER_HZ  # the seed's force plots are filtered at 100 Hz
# The weld between the forearm and the probe's cap whose reaction force the force sensor reads.
FORCE_SENSOR_JOINT = "ft_sensor"
LOG_PERIOD_S = 0.001


def experiment_target(scenario: Scenario):
    """The tip target of the scenario's experiment: the sinusoid starting from rest at its low
    point a quarter period before the seed's t = 0, the quadrant at its peak speed, the probing."""
    spec = scenario.spec
    if spec.experiment == "sinusoid":
        return Sinusoid(period_s=spec.sinusoid_period_s, start_s=-0.25 * spec.sinusoid_period_s)
    if spec.experiment == "quadrant":
        return Quadrant.with_peak_speed(spec.quadrant_peak_speed_m_per_s)
    return Probing(down_s=spec.probe_down_s, up_s=spec.probe_down_s, cycles_per_row=spec.probe_cycles_per_row, base_advance_rad=spec.probe_base_advance_rad)


def sinusoid_window_s(target: Sinusoid) -> tuple:
    """Seed Fig. 3a's error window: one period after the seed's t = one period (run time 10-18 s
    for the seed's 8 s, the run starting from rest at t = -2 s)."""
    return target.period_s - target.start_s, 2.0 * target.period_s - target.start_s


def identification_options(scenario: Scenario) -> dict:
    """The run's options: the identified model (seed 001 section 3.2, run on the simulated arm
    first and cached per process), unless the scenario asks for the true one."""
    if scenario.spec.model == "true":
        return {}
    found = identify(scenario.plant_config.time_step)
    return {
        "identified_base_parameters": found.base_parameters.tolist(),
        "identified_base_parameters_noisy": found.base_parameters_noisy.tolist(),
        "identified_coulomb_nm": found.coulomb_nm.tolist(),
        "identified_coulomb_noisy_nm": found.coulomb_noisy_nm.tolist(),
        "ramp_coulomb_nm": found.ramp_coulomb_nm.tolist(),
    }


def controller_model(scenario: Scenario, options: dict):
    """(WamModel, FrictionModel) the controller runs on: identified, identified from noisy
    recordings, or the arm's truth (`model: true`); the seed's table where `options` hold no
    identification."""
    spec = scenario.spec
    if spec.model == "true":
        beta = _truth_of_plant()
        return WamModel(beta), FrictionModel(VISCOUS_FRICTION_NM_S_PER_RAD, COULOMB_FRICTION_NM)
    if "identified_base_parameters" not in options:
        return WamModel(SEED_BASE_PARAMETERS), FrictionModel(SEED_BASE_PARAMETERS[NUM_INERTIAL:], SEED_COULOMB_NM)
    noisy = spec.model == "identified_noisy"
    beta = np.asarray(options["identified_base_parameters_noisy" if noisy else "identified_base_parameters"])
    coulomb = np.asarray(options["identified_coulomb_noisy_nm" if noisy else "identified_coulomb_nm"])
    return WamModel(beta), FrictionModel(beta[NUM_INERTIAL:], coulomb)


def _truth_of_plant() -> np.ndarray:
    plant, instance = arm_model_plant("wam")
    return true_base_parameters(plant, plant.CreateDefaultContext(), instance)


def build_minimum_impedance(scenario: Scenario, meshcat=None, **options) -> Station:
    """The `minimum_impedance` task's diagram: the WAM's plant with its stiction and the
    scenario's objects, the encoders, and the controller the scenario names, following the
    experiment's tip target from rest at its start.

    Args:
        options: the identified model (`identification_options`, which `runner.run` calls
            first). Without it the controller runs on the seed's published table, a datasheet
            model (as the exported diagrams do: the wiring is the same).
    """
    spec = scenario.spec
    builder = DiagramBuilder()
    parts = add_wam_plant(builder, scenario.plant_config, scenario.objects, scenario.contact_resolution_scale, stiction=spec.stiction, sensor_period_s=scenario.sensor.period_s)
    target = experiment_target(scenario)
    geometry = WamGeometry()
    start = inverse_kinematics_rad(target(0.0)[0], geometry)
    set_wam_start(parts, start)
    model, friction = controller_model(scenario, options)
    angles, rates = parts.encoders.GetOutputPort("joint_angles_rad"), parts.encoders.GetOutputPort("joint_velocities_rad_per_s")
    logs = {}
    if spec.controller == "minimum_impedance":
        gains = law_gains(spec.law, spec.stiffness_n_per_m, spec.damping_n_s_per_m, spec.acceleration_feedforward, spec.friction_feedforward)
        controller = builder.AddNamedSystem("minimum_impedance_controller", MinimumImpedanceController(model, friction, gains, target))
        builder.Connect(angles, controller.GetInputPort("joint_angles_rad"))
        builder.Connect(rates, controller.GetInputPort("joint_velocities_rad_per_s"))
        actuation = controller.GetOutputPort("actuation_nm")
        logs["torque_components_nm"] = controller.GetOutputPort("torque_components_nm")
    else:
        reference = builder.AddNamedSystem("joint_reference", JointReference(task_space_reference(target, geometry, start)))
        if spec.controller == "inverse_dynamics":
            controller = builder.AddNamedSystem("inverse_dynamics_controller", _stock_inverse_dynamics(spec.natural_frequency_rad_per_s))
            state = builder.AddNamedSystem("encoder_state", Multiplexer([4, 4]))
            builder.Connect(angles, state.get_input_port(0))
            builder.Connect(rates, state.get_input_port(1))
            builder.Connect(state.get_output_port(), controller.get_input_port_estimated_state())
            builder.Connect(reference.GetOutputPort("desired_state"), controller.get_input_port_desired_state())
            builder.Connect(reference.GetOutputPort("desired_acceleration"), controller.get_input_port_desired_acceleration())
            actuation = controller.get_output_port_control()
        else:
            controller = builder.AddNamedSystem("joint_pd_gravity", JointPdGravity(model, spec.joint_pd_stiffness_nm_per_rad, spec.joint_pd_damping_nm_s_per_rad))
            builder.Connect(angles, controller.GetInputPort("joint_angles_rad"))
            builder.Connect(rates, controller.GetInputPort("joint_velocities_rad_per_s"))
            builder.Connect(reference.GetOutputPort("desired_state"), controller.GetInputPort("desired_state"))
            actuation = controller.GetOutputPort("actuation_nm")
    connect_actuation(builder, parts, actuation)
    sensor_joint = parts.plant.GetJointByName(FORCE_SENSOR_JOINT, parts.arm.model_instance).index()
    force_sensor = add_probe_force_sensor(builder, parts.plant, sensor_joint, period_s=scenario.sensor.period_s, cutoff_hz=FORCE_FILTER_HZ)
    logs.update(
        probe_force_reading_S_n=force_sensor.reading_S_n,
        probe_force_filtered_S_n=force_sensor.filtered_S_n,
        plant_state=parts.plant.get_state_output_port(),
        joint_angles_rad=angles,
        actuation_nm=actuation,
        contact_truth=parts.truth.GetOutputPort("truth"),
    )
    loggers = {}
    log_ports(builder, loggers, logs, LOG_PERIOD_S)
    return built_station(builder, scenario, parts.plant, parts.scene_graph, parts.arm, parts.objects, loggers, meshcat, camera=([0.6, -1.6, 0.3], [0.5, 0.0, -0.2]))


def _stock_inverse_dynamics(natural_frequency_rad_per_s: float):
    """Drake's InverseDynamicsController on an exact model of the arm (its own plant): joint
    PD at the natural frequency, critically damped, no integral term. It has no Coulomb friction
    compensation."""
    model, _ = arm_model_plant("wam")
    w = natural_frequency_rad_per_s
    kp, kd = np.full(4, w**2), np.full(4, 2.0 * w)
    return InverseDynamicsController(model, kp, np.zeros(4), kd, True)


def tip_trajectory(log: dict) -> np.ndarray:
    """The cap's true centre over the run (from the plant's state: for scores)."""
    q = log["plant_state"][:, ACTIVE_JOINTS]
    return np.array([tip_position_m(qk) for qk in q])


def filtered_force_n(log: dict) -> np.ndarray:
    """The force sensor's filtered reading's magnitude (its 100 Hz Butterworth, on line), as the
    seed's force plots."""
    return np.linalg.norm(log["probe_force_filtered_S_n"], axis=1)


def true_filtered_force_n(log: dict, cutoff_hz: float = FORCE_FILTER_HZ) -> np.ndarray:
    """The true contact force's magnitude through the same 100 Hz Butterworth, off line: the
    summary's `max_contact_force_n`, the truth as every task reports it (0 in free space, where
    the sensor reads its noise)."""
    b, a = butter(2, cutoff_hz, fs=1.0 / LOG_PERIOD_S)
    return lfilter(b, a, true_force_n(log))


def sensor_force_n(log: dict) -> np.ndarray:
    """The force sensor's reading's magnitude, unfiltered (quantised, with its noise)."""
    return np.linalg.norm(log["probe_force_reading_S_n"], axis=1)


def tracking_errors_m(scenario: Scenario, log: dict) -> np.ndarray:
    """|X - X_o| of the true tip at each logged time."""
    target = experiment_target(scenario)
    X_o = np.array([target(t)[0] for t in log["time_s"]])
    return np.linalg.norm(tip_trajectory(log) - X_o, axis=1)


def probing_cycle_figures(scenario: Scenario, log: dict, filtered_n, cycle: int = 0) -> dict:
    """The impact peak (the force sensor's filtered reading's maximum), the impulse (its reading
    integrated over the contact) and the force after the impact (its reading's mean from 0.1 s
    after the touch) over probing cycle `cycle`. When the cap touches comes from the contact
    truth (bookkeeping only: the values are the sensor's; integrated over the whole cycle, its
    noise floor, about 0.05 N, would add 0.15 N s). The first (0) starts from rest above the
    block, the same at every K; a later one starts wherever the last left the arm, which at low K
    stiction holds centimetres off the path (at K = 125 N/m the cap stays 1.6 cm low, at 5 N/m
    6 cm high).
    `filtered_n` is `filtered_force_n(log)`."""
    target = experiment_target(scenario)
    t = log["time_s"]
    window = (t >= target.cycle_start_s(cycle)) & (t < target.cycle_start_s(cycle + 1))
    raw = true_force_n(log)
    if not window.any() or raw[window].max() <= 0:
        return {"impact_peak_force_n": 0.0, "impulse_per_cycle_n_s": 0.0, "force_after_impact_n": 0.0, "impact_time_s": None}
    inside = np.flatnonzero(window)
    touch = inside[np.argmax(raw[inside] > 0)]
    after = window & (t >= t[touch] + 0.1) & (raw > 0)
    read = np.where(raw > 0, sensor_force_n(log), 0.0)
    return {
        "impact_peak_force_n": float(filtered_n[window].max()),
        "impulse_per_cycle_n_s": float(np.trapezoid(read[window], t[window])),
        "force_after_impact_n": float(read[after].mean()) if after.any() else 0.0,
        "impact_time_s": float(t[touch]),
    }


def summarize_minimum_impedance(scenario: Scenario, station: Station, log: dict, status: str, rtf: float) -> dict:
    """The summary of a `minimum_impedance` run: the tracking error (free space) or the probing's
    forces, the torque components, and the identified model against the arm's truth."""
    spec = scenario.spec
    summary = base_summary(scenario, status, rtf)
    t = log["time_s"]
    force, filtered = true_force_n(log), filtered_force_n(log)
    summary.update(
        experiment=spec.experiment,
        controller=spec.controller,
        law=spec.law if spec.controller == "minimum_impedance" else None,
        stiffness_n_per_m=spec.stiffness_n_per_m,
        contact_detected=None,  # this controller senses no contact; it only limits its force
        first_contact_time_s=at_first(t, force > 0),
        max_contact_force_n=float(true_filtered_force_n(log).max()),
        contact_impulse_n_s=float(np.trapezoid(force, t)),
    )
    errors, target = tracking_errors_m(scenario, log), experiment_target(scenario)
    if spec.experiment == "sinusoid":
        start, end = sinusoid_window_s(target)
        window = (t >= start) & (t < end)
        summary["sinusoid_peak_speed_m_per_s"] = target.amplitude_m * 2.0 * np.pi / target.period_s
    elif spec.experiment == "quadrant":
        window = (t >= target.rest_s) & (t < target.rest_s + target.loop_s)
        summary["quadrant_corner_errors_m"] = [float(errors[np.searchsorted(t, c + 0.05)]) for c in target.corner_times_s]
        summary["quadrant_max_error_m"] = float(errors[window].max())
        summary["quadrant_peak_speed_m_per_s"] = target.peak_speed_m_per_s
    else:
        window = np.zeros(len(t), dtype=bool)  # the probing is scored by its forces, not tracking
        summary.update(probing_cycle_figures(scenario, log, filtered))
        cycles = [probing_cycle_figures(scenario, log, filtered, k) for k in range(int((t[-1] - target.rest_s + 1e-9) // target.cycle_s))]
        summary.update(
            raster_cycles=len(cycles),
            impulse_by_cycle_n_s=[c["impulse_per_cycle_n_s"] for c in cycles],
            impact_peak_by_cycle_n=[c["impact_peak_force_n"] for c in cycles],
        )
    summary["rms_tracking_error_m"] = float(np.sqrt(np.mean(errors[window] ** 2))) if window.any() else None
    if "torque_components_nm" in log:
        parts = log["torque_components_nm"].reshape(len(t), len(COMPONENTS), 3)
        summary["torque_rms_nm"] = {name: np.sqrt((parts[:, i] ** 2).mean(axis=0)).tolist() for i, name in enumerate(COMPONENTS)}
    if spec.model != "true":
        summary.update(identification_summary(station, identify(scenario.plant_config.time_step)))
    return summary


def identification_summary(station: Station, found) -> dict:
    """How far the identified model is from the arm as built (scores only): the largest relative
    error of the ten base parameters, noise-free and noisy, of the gravity terms (m r) with noise,
    and of the Coulomb S."""
    context = station.plant.CreateDefaultContext()
    truth = true_base_parameters(station.plant, context, station.arm.model_instance)
    noisy = relative_errors(found.base_parameters_noisy, truth)

    def coulomb_error(estimate):
        return float(np.max(np.abs(estimate - COULOMB_FRICTION_NM) / COULOMB_FRICTION_NM))

    return {
        "identification_base_max_rel_error": max(relative_errors(found.base_parameters, truth).values()),
        "identification_base_max_rel_error_noisy": max(noisy.values()),
        "identification_gravity_max_rel_error_noisy": max(noisy[BASE_PARAMETER_NAMES[i]] for i in GRAVITY_PARAMETERS),
        "coulomb_max_rel_error": coulomb_error(found.ramp_coulomb_nm),
        "coulomb_at_2deg_max_rel_error": coulomb_error(found.ramp_coulomb_at_stop_nm),
        "coulomb_fit_max_rel_error": coulomb_error(found.coulomb_nm),
    }


def plot_minimum_impedance(log: dict, summary: dict, out_dir, station: Station) -> list:
    """Tracking (Fig. 3), torque components (Fig. 4) or the probing's force (Fig. 5)."""
    plt = pyplot()
    out_dir = Path(out_dir)
    t = log["time_s"]
    tip = tip_trajectory(log)
    paths = []
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    axes[0].plot(t, tip[:, 0], label="x")
    axes[0].plot(t, tip[:, 2], label="z")
    axes[0].set_ylabel("tip (m)")
    axes[0].legend()
    if summary.get("experiment") == "probing":
        axes[1].plot(t, filtered_force_n(log), label=f"force sensor, {FORCE_FILTER_HZ:.0f} Hz")
        axes[1].set_ylabel("force (N)")
    elif "torque_components_nm" in log:
        parts = log["torque_components_nm"].reshape(len(t), len(COMPONENTS), 3)
        for i, name in enumerate(COMPONENTS):
            axes[1].plot(t, parts[:, i, 1], label=f"{name}, joint 2")
        axes[1].set_ylabel("torque (N m)")
    axes[1].set_xlabel("time (s)")
    axes[1].legend()
    fig.suptitle(f"{summary.get('experiment')} under {summary.get('controller')}")
    path = out_dir / "minimum_impedance.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    paths.append(path)
    return paths


TASK = Task(
    name="minimum_impedance",
    section="minimum_impedance",
    spec_type=MinimumImpedanceSpec,
    check_spec=check_minimum_impedance_spec,
    build=build_minimum_impedance,
    summarize=summarize_minimum_impedance,
    plot=plot_minimum_impedance,
    arms=("wam",),
    shipped_scenario="wam_probing.yaml",
    prepare=identification_options,
)
