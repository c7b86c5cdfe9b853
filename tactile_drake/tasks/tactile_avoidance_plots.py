"""The tactile avoidance's figures (seed 000 Fig. 7 b-d): the scene, the contour found over the
true outlines, and the contact force over time with the stages."""

from pathlib import Path

import numpy as np

from tactile_drake.base.plotting import pyplot, save_figure
from tactile_drake.control.contour_state import STAGE_NAMES
from tactile_drake.core.scoring import true_force_n
from tactile_drake.core.station import Station
from tactile_drake.perception.arm_model import ArmModel
from tactile_drake.perception.contour import IN_PLANE, XZ, gathered_points
from tactile_drake.world.outline import true_outlines_xz


def plot_avoidance(log: dict, summary: dict, out_dir, station: Station) -> list:
    """Seed 000 Fig. 7 b-d: the whole scene, then the contact points and the summary's linear,
    arc and quadratic B-spline interpolations over the true outlines (one per object); and the
    contact force over time with the set value, the stages shaded. Writes `contour.png` and
    `force.png`; returns their paths."""
    out_dir = Path(out_dir)
    outlines_xz = true_outlines_xz(station.objects)
    points = gathered_points(log)[:, IN_PLANE]
    pivot_s = summary.get("contour_pivot_time_s")
    curves = {"control": "contour_control_points_m", "linear": "contour_linear_m", "arc": "contour_arc_m", "bspline": "contour_estimated_m"}
    contour = {kind: np.asarray(summary[key])[:, XZ] for kind, key in curves.items()} if summary.get("contour_estimated_m") else {}
    plt = pyplot()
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
    contour_path = save_figure(fig, out_dir / "contour.png", dpi=90)

    t = log["time_s"]
    stage = log["stage"][:, 0].astype(int)
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.plot(t, true_force_n(log), "C3", label="contact force (truth)")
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
    force_path = save_figure(fig, out_dir / "force.png", dpi=90)
    return [contour_path, force_path]


def _plot_scene(ax, log, summary, outlines_xz, points):
    """The whole scene in the arm's plane: every object's outline, the arm at the start and at
    the end, the tip's path (the plant's angles: truth, for the picture) and the contact points."""
    model = ArmModel(summary["arm"])
    angles = log["plant_state"][:, model.arm.link_q]
    for outline in outlines_xz:
        ax.fill(outline[:, 0], outline[:, 1], color="0.85", ec="k", lw=1)
    tips = np.array([model.forearm_line_m(q)[1][XZ] for q in angles[:: max(1, len(angles) // 400)]])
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
