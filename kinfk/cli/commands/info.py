"""``kinfk info``: a summary of a robot (name, root, counts, degrees of freedom, mimic joints, tips),
and the forward-kinematics kernel that poses it (compiled, or NumPy where kinfk was installed without a compiler).

Long name lists in the text are cut to their first names and a count, so a 100,000-link robot
(issue 11) prints a short summary; ``--json`` lists every name.
"""

from __future__ import annotations

import argparse
import itertools
import json
from collections import Counter
from collections.abc import Sequence

from ...errors import printable
from ...model import JOINT_TYPES
from ...robot import Robot
from ...solver import kernel_description
from ..command import EXIT_BAD_ROBOT, EXIT_OK, EXIT_USAGE, add_command, exit_codes
from ..describe import tips
from ..messages import plural
from ..options.robot_file import add_robot_arguments, load_robot

NAMES_SHOWN = 20  # names of one info row before "… and N more"

EPILOG = f"""\
Long lists (degrees of freedom, tips, floating and planar joints, mimic rows) show their first
{NAMES_SHOWN} entries and how many more there are; --json lists every one.
example: kinfk info robots/gripper.urdf --json
{exit_codes(EXIT_OK, EXIT_BAD_ROBOT, EXIT_USAGE)}"""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        sub,
        "info",
        run,
        help="summarise a robot: root, counts, degrees of freedom, mimic joints",
        description="Summarise a robot: name, root, counts of links and joints by type, degrees of freedom, mimic joints.",
        epilog=EPILOG,
    )
    add_robot_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print JSON")


def info_record(robot: Robot) -> dict[str, object]:
    types = Counter(j.type for j in robot.joints)
    return {
        "robot": robot.name,
        "file": robot.model.file,
        "root": robot.root,
        "links": len(robot.link_names),
        "joints": {t: types[t] for t in JOINT_TYPES if types[t]},
        "dof": robot.dof,
        "joint_names": list(robot.joint_names),
        "mimic": {
            f: {"leader": m.joint, "multiplier": m.multiplier, "offset": m.offset} for f, m in robot.model.mimic_of.items()
        },
        "floating": list(robot.floating_joints),
        "planar": list(robot.planar_joints),
        "tips": tips(robot),
        "errors": [str(f) for f in robot.findings if f.severity == "error"],
        "warnings": [str(f) for f in robot.findings if f.severity == "warning"],
        "kernel": kernel_description(),
    }


def shown(names: Sequence[str], limit: int = NAMES_SHOWN) -> str:
    """``a, b, c``, or the first ``limit`` names and ``… and N more (--json lists them all)``."""
    if len(names) <= limit:
        return ", ".join(names)
    return ", ".join(names[:limit]) + f", … and {len(names) - limit:,} more (--json lists them all)"


def run(args: argparse.Namespace) -> int:
    robot = load_robot(args)
    rec = info_record(robot)
    if args.json:
        print(json.dumps(rec, indent=2))  # one write: json.dump's many small ones are slow when stdout is unbuffered
        return EXIT_OK
    joints = rec["joints"]
    assert isinstance(joints, dict)
    rows = [
        ("robot", robot.name),
        ("file", robot.model.file),
        ("root", robot.root),
        ("links", str(rec["links"])),
        ("joints", f"{sum(joints.values())}: " + ", ".join(f"{n} {t}" for t, n in joints.items()) if joints else "0"),
        ("dof", f"{robot.dof}: " + shown(robot.joint_names) if robot.dof else "0"),
    ]
    mimic = robot.model.mimic_of
    for follower, of in itertools.islice(mimic.items(), NAMES_SHOWN):
        m, o = of.multiplier, of.offset
        rows.append(("mimic", f"{follower} = {m:g} × {of.joint} {'+' if o >= 0 else '-'} {abs(o):g}"))
    if len(mimic) > NAMES_SHOWN:
        rows.append(("mimic", f"… and {len(mimic) - NAMES_SHOWN:,} more (--json lists them all)"))
    if robot.floating_joints:
        how = "--floating NAME=x,y,z,roll,pitch,yaw, or fk(..., floating={name: T})"
        rows.append(("floating", shown(robot.floating_joints) + f"  (set with {how})"))
    if robot.planar_joints:
        how = "--planar NAME=u,v,angle, or fk(..., planar={name: (u, v, angle)})"
        rows.append(("planar", shown(robot.planar_joints) + f"  (set with {how})"))
    rows.append(("tips", shown(rec["tips"])))  # type: ignore[arg-type]
    if robot.findings:
        counts = Counter(f.severity for f in robot.findings)
        tally = ", ".join(plural(counts[s], s) for s in ("error", "warning", "info") if counts[s])
        source = robot.model.file.removesuffix("#expanded")  # check expands it again
        flag = " --xacro" if args.xacro and source != robot.model.file else ""
        check = (
            "kinfk check - lists them, given the same URDF" if source == "<stdin>" else f"kinfk check{flag} {source} lists them"
        )
        rows.append(("findings", f"{tally} ({check})"))
    rows.append(("kernel", str(rec["kernel"])))
    width = max(len(key) for key, _ in rows)
    print("\n".join(f"{key:<{width}}  {printable(value, None)}" for key, value in rows))  # a file's names
    return EXIT_OK
