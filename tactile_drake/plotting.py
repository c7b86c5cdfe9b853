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
