"""``kinfk tree`` (the kinematic tree drawn with ├── / └──) and ``kinfk info`` (a summary)."""

from __future__ import annotations

import argparse
import json
from collections import Counter

from .cli_args import add_robot_options, load_robot, plural
from .describe import joint_summary
from .model import JOINT_TYPES, Joint
from .robot import Robot


def add_parser(sub: argparse._SubParsersAction) -> None:
    tree = sub.add_parser(
        "tree",
        help="draw the kinematic tree",
        description="Draw the kinematic tree: each link with the joint that carries it, its type, axis and limits.",
        epilog="example: kinfk tree robots/quadruped.urdf\nexit codes: 0 ok, 1 the robot file is bad, 2 bad usage.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    tree.add_argument("file", metavar="FILE", help="URDF or xacro file, or an installed robot's name (kinfk robots)")
    add_robot_options(tree)
    tree.set_defaults(run=run_tree)
    info = sub.add_parser(
        "info",
        help="summarise a robot: root, counts, degrees of freedom, mimic joints",
        description="Summarise a robot: name, root, counts of links and joints by type, degrees of freedom, mimic joints.",
        epilog="example: kinfk info robots/gripper.urdf --json\nexit codes: 0 ok, 1 the robot file is bad, 2 bad usage.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    info.add_argument("file", metavar="FILE", help="URDF or xacro file, or an installed robot's name (kinfk robots)")
    add_robot_options(info)
    info.add_argument("--json", action="store_true", help="print JSON")
    info.set_defaults(run=run_info)


def tree_lines(robot: Robot) -> list[str]:
    """The tree, root first, siblings in file order (iterative, so deep chains are fine)."""
    children: dict[str, list[Joint]] = {}
    for joint in robot.joints:
        children.setdefault(joint.parent, []).append(joint)
    lines = [robot.root]
    stack: list[tuple[Joint, str, bool]] = [
        (j, "", k == len(children.get(robot.root, [])) - 1) for k, j in enumerate(children.get(robot.root, []))
    ][::-1]
    while stack:
        joint, prefix, last = stack.pop()
        lines.append(f"{prefix}{'└── ' if last else '├── '}{joint.child}  ← {joint.name}: {joint_summary(robot, joint)}")
        below = children.get(joint.child, [])
        inner = prefix + ("    " if last else "│   ")
        stack.extend((j, inner, k == len(below) - 1) for k, j in reversed(list(enumerate(below))))
    return lines


def run_tree(args: argparse.Namespace) -> int:
    robot = load_robot(args)
    print(f"{robot.name}: {len(robot.link_names)} links, {robot.dof} degrees of freedom")
    print("\n".join(tree_lines(robot)))
    return 0


def info_record(robot: Robot) -> dict[str, object]:
    types = Counter(j.type for j in robot.joints)
    parents = {j.parent for j in robot.joints}
    return {
        "robot": robot.name,
        "file": robot.model.file,
        "root": robot.root,
        "links": len(robot.link_names),
        "joints": {t: types[t] for t in JOINT_TYPES if types[t]},
        "dof": robot.dof,
        "joint_names": list(robot.joint_names),
        "mimic": {f: {"leader": lead, "multiplier": m, "offset": o} for f, (lead, m, o) in robot.model.mimic_of.items()},
        "floating": list(robot.floating_joints),
        "planar": list(robot.planar_joints),
        "tips": [name for name in robot.link_names if name not in parents],
        "errors": [str(f) for f in robot.findings if f.severity == "error"],
        "warnings": [str(f) for f in robot.findings if f.severity == "warning"],
    }


def run_info(args: argparse.Namespace) -> int:
    robot = load_robot(args)
    rec = info_record(robot)
    if args.json:
        print(json.dumps(rec, indent=2))
        return 0
    joints = rec["joints"]
    assert isinstance(joints, dict)
    rows = [
        ("robot", robot.name),
        ("file", robot.model.file),
        ("root", robot.root),
        ("links", str(rec["links"])),
        ("joints", f"{sum(joints.values())}: " + ", ".join(f"{n} {t}" for t, n in joints.items()) if joints else "0"),
        ("dof", f"{robot.dof}: " + ", ".join(robot.joint_names) if robot.dof else "0"),
    ]
    for follower, (leader, m, o) in robot.model.mimic_of.items():
        rows.append(("mimic", f"{follower} = {m:g} × {leader} {'+' if o >= 0 else '-'} {abs(o):g}"))
    if robot.floating_joints:
        rows.append(("floating", ", ".join(robot.floating_joints) + "  (set with fk(..., floating={name: T}))"))
    if robot.planar_joints:
        rows.append(("planar", ", ".join(robot.planar_joints) + "  (set with fk(..., planar={name: (u, v, angle)}))"))
    rows.append(("tips", ", ".join(rec["tips"])))  # type: ignore[arg-type]
    if robot.findings:
        counts = Counter(f.severity for f in robot.findings)
        shown = ", ".join(plural(counts[s], s) for s in ("error", "warning", "info") if counts[s])
        rows.append(("findings", f"{shown} (kinfk check {robot.model.file} lists them)"))
    width = max(len(key) for key, _ in rows)
    print("\n".join(f"{key:<{width}}  {value}" for key, value in rows))
    return 0
