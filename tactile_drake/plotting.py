"""Matplotlib figures of a run, saved next to its summary."""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

JOINT_LABELS = ("joint 1 (shoulder roll)", "joint 2", "joint 3", "joint 4 (elbow)")


def plot_press(log: dict, summary: dict, out_dir) -> Path:
    """Elbow and shoulder torques (reading, true spring torque, external estimate), the true
    contact force against its set value, and the joint angles."""
    t = log["time_s"]
    fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
    ax = axes[0]
    for j, style in ((0, "C0"), (3, "C1")):
        ax.plot(t, log["measured_torque_nm"][:, j], style, label=f"{JOINT_LABELS[j]}: reading")
        ax.plot(t, log["spring_torque_nm"][:, j], style + "--", lw=1, label=f"{JOINT_LABELS[j]}: true spring torque")
        ax.plot(t, log["external_torque_nm"][:, j], style + ":", label=f"{JOINT_LABELS[j]}: external (estimate)")
    ax.set_ylabel("torque [Nm]")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("Torque sensors")
    ax = axes[1]
    ax.plot(t, log["contact_truth"][:, 3], "C3", label="contact force (truth)")
    setpoint = summary.get("contact_force_setpoint_n")
    if setpoint:
        ax.axhline(setpoint, color="k", ls="--", lw=1, label="set force")
    if summary.get("first_contact_time_s") is not None:
        ax.axvline(summary["first_contact_time_s"], color="C2", lw=1, label="contact detected")
    ax.set_ylabel("force [N]")
    ax.legend(fontsize=8)
    ax = axes[2]
    ax.plot(t, np.degrees(log["motor_angles_rad"][:, 3]), "C1", label="elbow motor angle (encoder)")
    ax.set_ylabel("angle [deg]")
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = Path(out_dir) / "press.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


PLOTS = {"press": plot_press}


def plot_stiffness_probe(log: dict, summary: dict, out_dir) -> Path:
    """One probe: elbow external torque against the elbow motor angle (Fig. 5), with the
    estimator's torque levels, and the true contact force over time."""
    t = log["time_s"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    contact = log["contact_flags"].any(axis=1)
    ax = axes[0]
    angle = np.degrees(log["motor_angles_rad"][:, 3])
    ax.plot(angle[contact], np.abs(log["external_torque_nm"][contact, 3]), "C1", lw=1)
    if summary.get("contact_distance_m"):
        for f in (1.0, 3.0):
            ax.axhline(f * summary["contact_distance_m"], color="k", ls=":", lw=1)
    ax.set_xlabel("elbow motor angle [deg]")
    ax.set_ylabel("elbow external torque [Nm]")
    k, k_true = summary.get("stiffness_estimate_n_per_m"), summary.get("stiffness_true_n_per_m")
    ax.set_title(f"k_o estimate {k:.0f} N/m, truth {k_true:.0f} N/m" if k and k_true else "no estimate")
    ax = axes[1]
    ax.plot(t, log["contact_truth"][:, 3], "C3", label="contact force (truth)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force [N]")
    ax.legend()
    fig.tight_layout()
    path = Path(out_dir) / "stiffness_probe.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_stiffness_study(logs: dict, summaries: dict, out_dir) -> Path:
    """Seed 000 Figs. 5 and 4 for a set of probes: torque against angle per material (a-e),
    d tau / dt on aluminium (f), measured against model gravity torque and the error (Fig. 4)."""
    fig, axes = plt.subplots(2, 4, figsize=(16, 7))
    for ax, (material, log) in zip(axes.flat[:5], logs.items()):
        contact = log["contact_flags"].any(axis=1)
        angle = np.degrees(log["motor_angles_rad"][contact, 3])
        ax.plot(angle - angle[0] if len(angle) else angle, np.abs(log["external_torque_nm"][contact, 3]), "C1")
        s = summaries[material]
        k_o = s["stiffness_estimate_n_per_m"]
        k_o_text = f"{k_o:.0f}" if k_o is not None else "rigid"
        ax.set_title(f"{material}: k_o {k_o_text} (truth {s['stiffness_true_n_per_m'] or 0:.0f}) N/m", fontsize=9)
        ax.set_xlabel("elbow angle from contact [deg]")
        ax.set_ylabel("torque [Nm]")
    if "aluminium" in logs:
        log = logs["aluminium"]
        ax = axes.flat[5]
        ax.plot(log["time_s"], log["torque_rate_nm_per_s"][:, 3], "C0")
        ax.set_title("aluminium: d tau / dt at the elbow (Fig. 5 f)", fontsize=9)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("dtau/dt [Nm/s]")
    log = next(iter(logs.values()))
    free = ~log["contact_flags"].any(axis=1)
    ax = axes.flat[6]
    ax.plot(log["time_s"][free], log["measured_torque_nm"][free, 3], label="measured")
    ax.plot(log["time_s"][free], log["model_gravity_torque_nm"][free, 3], "--", label="model gravity")
    ax.set_title("elbow: measured and model gravity torque (Fig. 4 a)", fontsize=9)
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=8)
    ax = axes.flat[7]
    ax.plot(log["time_s"][free], log["external_torque_nm"][free, 3], "C2")
    ax.set_title("elbow: estimation error in free motion (Fig. 4 b)", fontsize=9)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("torque [Nm]")
    fig.tight_layout()
    path = Path(out_dir) / "stiffness_study.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


PLOTS["stiffness_probe"] = plot_stiffness_probe


def plot_avoidance(log: dict, summary: dict, out_dir, outlines_xz=()) -> list:
    """Seed 000 Fig. 7 b-d: the whole scene, then the contact points and their linear, arc and
    quadratic B-spline interpolations over the true outlines (one per object); and the contact
    force over time with the set value, the stages shaded. Writes `contour.png` and
    `force.png`; returns their paths."""
    from tactile_drake.avoidance_summary import gathered_points, points_over_vertex, reconstruct_contour
    from tactile_drake.systems.contour_tracker import STAGE_NAMES

    out_dir = Path(out_dir)
    gathered = gathered_points(log)
    points = gathered[:, [1, 3]]
    pivot_s = summary.get("contour_pivot_time_s")
    # As in the summary: the points of a pivot over a vertex are that vertex.
    traced = points_over_vertex(gathered, np.asarray(summary["contour_pivot_point_m"])[[0, 2]], pivot_s) if pivot_s else gathered
    contour = reconstruct_contour(traced[:, [1, 3]])
    fig = plt.figure(figsize=(20, 5))
    scene = fig.add_subplot(1, 4, 1)
    _plot_scene(scene, log, summary, outlines_xz, points)
    first = fig.add_subplot(1, 4, 2)
    axes = [first] + [fig.add_subplot(1, 4, i, sharex=first, sharey=first) for i in (3, 4)]
    for ax, kind, title in zip(axes, ("linear", "arc", "bspline"), ("linear (Fig. 7 b)", "arc (Fig. 7 c)", "quadratic B-spline, eq. 9 (Fig. 7 d)")):
        for index, outline in enumerate(outlines_xz):
            ax.plot(outline[:, 0], outline[:, 1], "k", lw=1, label="true outline" if index == 0 else None)
        ax.plot(points[:, 0], points[:, 1], ".", color="C7", ms=3, label="contact points")
        if contour:
            ax.plot(contour["control"][:, 0], contour["control"][:, 1], "o", color="C1", ms=4, mfc="none", label="control points")
            ax.plot(contour[kind][:, 0], contour[kind][:, 1], "C3", lw=2, label=kind)
        for index, (point, axis) in enumerate(summary.get("touch_lines_m") or []):
            # The first touch's and the release's surface lines, 6 cm either side of where they meet.
            middle = np.asarray(summary.get("vertex_estimated_m") or point)
            along = (middle - np.asarray(point)) @ np.asarray(axis)
            ends = np.asarray(point) + np.outer([along - 0.06, along + 0.06], axis)
            ax.plot(ends[:, 0], ends[:, 2], "--", color="C2", lw=1, label="first touch, release" if index == 0 else None)
        vertex = summary.get("vertex_estimated_m")
        if vertex:
            ax.plot(vertex[0], vertex[2], "x", color="C2", ms=12, mew=2, label="vertex found")
        ax.set_title(title)
        ax.set_xlabel("x [m]")
        ax.set_aspect("equal")
        if len(points):
            span = max(np.ptp(points[:, 0]), np.ptp(points[:, 1]), 0.05)
            centre = points.mean(axis=0)
            ax.set_xlim(centre[0] - span, centre[0] + span)
            ax.set_ylim(centre[1] - span, centre[1] + span)
    axes[0].legend(fontsize=8)
    error = summary.get("contour_error_max_m")
    pivot = f" (those of {pivot_s[0]:.1f}-{pivot_s[1]:.1f} s, a pivot over the vertex, are the vertex)" if pivot_s else ""
    fig.suptitle(f"contour from the forearm's contact points{pivot}" + (f": B-spline within {1e3 * error:.1f} mm of the surface" if error is not None else ""))
    fig.tight_layout()
    contour_path = out_dir / "contour.png"
    fig.savefig(contour_path, dpi=90)
    plt.close(fig)

    t = log["time_s"]
    stage = log["stage"][:, 0].astype(int)
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(t, log["contact_truth"][:, 3], "C3", label="contact force (truth)")
    ax.plot(t, log["contact_force_estimate_n"][:, 0], "C0", lw=0.8, alpha=0.7, label="contact force (estimate)")
    setpoint = summary.get("contact_force_setpoint_n")
    if setpoint:
        ax.axhline(setpoint, color="k", ls="--", lw=1, label="set force")
    for index, name in enumerate(STAGE_NAMES):
        on = stage == index
        if on.any():
            ax.fill_between(t, 0, 1, where=on, transform=ax.get_xaxis_transform(), alpha=0.08, color=f"C{index}", label=f"stage: {name}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force [N]")
    ax.legend(fontsize=7, ncol=3)
    fig.tight_layout()
    force_path = out_dir / "force.png"
    fig.savefig(force_path, dpi=90)
    plt.close(fig)
    return [contour_path, force_path]


def _plot_scene(ax, log, summary, outlines_xz, points):
    """The whole scene in the arm's plane: every object's outline, the arm at the start and at
    the end, the tip's path (the plant's angles: truth, for the picture) and the contact points."""
    from tactile_drake.arm_model import ArmModel

    model = ArmModel(summary["arm"])
    angles = log["plant_state"][:, model.arm.link_q]
    for outline in outlines_xz:
        ax.fill(outline[:, 0], outline[:, 1], color="0.85", ec="k", lw=1)
    tips = np.array([model.forearm_line_m(q)[1][[0, 2]] for q in angles[:: max(1, len(angles) // 400)]])
    ax.plot(tips[:, 0], tips[:, 1], "C0", lw=1, label="tip's path")
    for q, style, label in ((angles[0], "C7", "arm at the start"), (angles[-1], "C0", "arm at the end")):
        elbow, tip = model.forearm_line_m(q)
        ax.plot([0.0, elbow[0], tip[0]], [0.0, elbow[2], tip[2]], style, lw=4, alpha=0.6, solid_capstyle="round", label=label)
    ax.plot(points[:, 0], points[:, 1], ".", color="C3", ms=3, label="contact points")
    target = summary.get("target_tip_m")
    if target:
        ax.plot(target[0], target[2], "*", color="C2", ms=12, label="target")
    ax.set_title("the scene")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="upper right")


PLOTS["tactile_avoidance"] = plot_avoidance
