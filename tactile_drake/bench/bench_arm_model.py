"""`tactile-drake bench arm-model`: what one tick's evaluations of the arm model cost through each
engine (`ArmModel`'s ENGINES), side by side in one process. Nothing here is a timed test."""

import timeit

import numpy as np

from tactile_drake.perception.arm_model import ENGINES, ArmModel


def tick_bundle(model: ArmModel, link_angles_rad, link_velocities_rad_per_s, distance_from_elbow_m: float):
    """What the perception and control systems ask of the arm model in one tick: the gravity
    torque, the mass matrix, the Coriolis torque, the forearm's line and a point's Jacobian."""
    model.torque_nm(link_angles_rad)
    model.mass_matrix(link_angles_rad)
    model.coriolis_torque_nm(link_angles_rad, link_velocities_rad_per_s)
    model.forearm_line_m(link_angles_rad)
    model.forearm_point_jacobian(link_angles_rad, distance_from_elbow_m)


def arm_model_benchmark(arm_name: str = "tsetserukou", calls: int = 2000, repeats: int = 7, seed: int = 0) -> dict:
    """Microseconds per call of the tick's bundle at new angles each call (so that no cache
    holds), for each engine: the least and the median of `repeats` timings of `calls` calls,
    the engines alternating; and the largest difference between their results (at the last
    angles timed)."""
    models = {engine: ArmModel(arm_name, engine=engine) for engine in ENGINES}
    n = models[ENGINES[0]].arm.num_joints
    rng = np.random.default_rng(seed)
    angles = rng.uniform(-1.5, 1.5, size=(calls, n))
    rates = rng.uniform(-1.0, 1.0, size=(calls, n))
    times = {engine: [] for engine in ENGINES}
    for _ in range(repeats):
        for engine, model in models.items():
            times[engine].append(1e6 * timeit.timeit(lambda: _ticks(model, angles, rates), number=1) / calls)
    results = {engine: _bundle_values(model, angles[-1], rates[-1], 0.1) for engine, model in models.items()}
    first, *others = results.values()
    difference = max(float(np.max(np.abs(a - b))) for other in others for a, b in zip(first, other))
    return {
        "arm": arm_name,
        "calls": calls,
        "repeats": repeats,
        "us_per_bundle_min": {engine: min(t) for engine, t in times.items()},
        "us_per_bundle_median": {engine: float(np.median(t)) for engine, t in times.items()},
        "max_difference": difference,
    }


def _ticks(model: ArmModel, angles, rates):
    for q, v in zip(angles, rates):
        tick_bundle(model, q, v, 0.1)


def _bundle_values(model: ArmModel, q, v, d) -> list:
    point, jacobian = model.forearm_point_jacobian(q, d)
    return [model.torque_nm(q), model.mass_matrix(q), model.coriolis_torque_nm(q, v), *model.forearm_line_m(q), point, jacobian]
