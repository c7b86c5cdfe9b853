"""An arm a user names by its model file, in a scenario (`arm_model:`), without a module here:
its URDF or SDFormat file, the packages its `package://` URLs name, its joints, the links that
may be touched and its rated joint torques. The arm is rigid-jointed, with a joint-torque sensor
on each joint (the link side), as `arms/panda.py` describes the Panda; the scenario's `sensor:`
section gives the sensors' fractions and bits.

`model_file_description` turns the section into an `ArmDescription`; `tactile_drake.arms.register_arm`
puts it in the registry under the scenario's `arm:` name, so that every layer reads it as any
other arm.
"""

import dataclasses
import typing
from pathlib import Path

from tactile_drake.arms.description import JOINT_TORQUE, ArmDescription


@dataclasses.dataclass
class ArmModelSpec:
    # The arm's URDF or SDFormat file: a path (relative to the scenario file's folder) or a
    # package:// URL of one of `packages`.
    model: str = ""
    # The packages its package:// URLs name: {package name: folder} (relative to the scenario
    # file's folder).
    packages: typing.Dict[str, str] = dataclasses.field(default_factory=dict)
    # The frame welded to the world at the origin.
    base_frame: str = ""
    # The arm's joints, base to tip (revolute; one degree of freedom each).
    joints: typing.List[str] = dataclasses.field(default_factory=list)
    # The bodies a contact may touch; empty: every joint's child body.
    contact_links: typing.List[str] = dataclasses.field(default_factory=list)
    # Joints of the file to weld at their zero position (a gripper's fingers).
    welded_joints: typing.List[str] = dataclasses.field(default_factory=list)
    # The rated joint torques, N m, one per joint: the torque sensors' full scale, and the
    # actuators' limits where the file declares none.
    joint_torque_limits_nm: typing.List[float] = dataclasses.field(default_factory=list)
    # Whether its own collision geometries may touch each other (beyond adjacent bodies).
    self_collisions: bool = False
    # The plant's discrete step, s.
    time_step_s: float = 0.001


def _resolved(path: str, base_dir: Path) -> Path:
    p = Path(path).expanduser()
    return p if p.is_absolute() else (base_dir / p).resolve()


def model_file_description(name: str, spec: ArmModelSpec, base_dir: Path) -> ArmDescription:
    """The ArmDescription of the arm `spec` names, under `name`. ValueError naming the field
    (`model`, `packages.<name>`, `joints`, `joint_torque_limits_nm`, ...) where it cannot be."""
    if not spec.model:
        raise ValueError("model: the arm's URDF or SDFormat file (a path or a package:// URL) is required")
    packages = {}
    for package, folder in spec.packages.items():
        resolved = _resolved(folder, base_dir)
        if not resolved.is_dir():
            raise ValueError(f"packages.{package}: {resolved} is not a folder")
        packages[package] = resolved
    if spec.model.startswith("package://"):
        package = spec.model[len("package://"):].split("/", 1)[0]
        if package not in packages:
            raise ValueError(f"model: {spec.model} names the package {package!r}, which packages does not give")
        url = spec.model
    else:
        path = _resolved(spec.model, base_dir)
        if not path.is_file():
            raise ValueError(f"model: {path} is not a file")
        if path.suffix.lower() not in (".urdf", ".sdf", ".xml"):
            raise ValueError(f"model: {path.name} is neither URDF nor SDFormat (.urdf, .sdf)")
        url = path.as_uri()
    if not spec.base_frame:
        raise ValueError("base_frame: the frame welded to the world is required")
    if not spec.joints:
        raise ValueError("joints: the arm's joints, base to tip, are required")
    if len(spec.joint_torque_limits_nm) != len(spec.joints):
        raise ValueError(f"joint_torque_limits_nm: one rated torque per joint ({len(spec.joints)}), got {len(spec.joint_torque_limits_nm)}")
    if min(spec.joint_torque_limits_nm) <= 0:
        raise ValueError(f"joint_torque_limits_nm: must be positive, got {spec.joint_torque_limits_nm}")
    if not spec.time_step_s > 0:
        raise ValueError(f"time_step_s: must be positive, got {spec.time_step_s!r}")
    return ArmDescription(
        name=name,
        model_url=url,
        base_frame=spec.base_frame,
        joint_names=tuple(spec.joints),
        joint_labels=tuple(spec.joints),
        elastic=None,
        contact_links=tuple(spec.contact_links),
        sensors=(JOINT_TORQUE,),
        time_step_s=spec.time_step_s,
        package_map=(lambda: dict(packages)) if packages else None,
        welded_joints=tuple(spec.welded_joints),
        joint_torque_limits_nm=tuple(float(x) for x in spec.joint_torque_limits_nm),
        self_collisions=spec.self_collisions,
    )
