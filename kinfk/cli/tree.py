"""``kinfk tree`` (the kinematic tree drawn with ├── / └──) and ``kinfk info`` (a summary).

Both stream their output and keep memory linear in the robot (issue 11: a 100,000-link chain):
the tree is walked with an explicit stack and written line by line, indentation stops growing
at ``--max-indent`` levels (deeper lines say their depth instead), and long name lists in
``info``'s text are cut to their first names and a count.
"""

from __future__ import annotations

import argparse
import itertools
import json
from collections import Counter
from collections.abc import Iterator, Sequence

from ..model import JOINT_TYPES, Joint
from ..robot import Robot
from .args import add_robot_options, load_robot, plural
from .describe import joint_summary, write_lines

MAX_INDENT = 32  # levels drawn with │ / spaces (128 columns); deeper links carry "… (depth d)" instead
NAMES_SHOWN = 20  # names of one info row before "… and N more"

TREE_EPILOG = f"""\
Each link is drawn under the link it hangs from, with the joint that carries it:
  LINK  ← JOINT: type, axis, limits (mimics: the leader, multiplier and offset)
Very deep trees: the first {MAX_INDENT} levels are indented (--max-indent N changes it); a link deeper
than that is drawn at that indentation with its depth (joints from the root) before its branch, e.g.
  │   │   … (depth 40) └── link40  ← j40: revolute about +z, [-1, 1] rad
and its parent is the nearest line above it of depth one less. Every line then stays short, so a
100,000-link chain prints in time and memory linear in its size.
example: kinfk tree robots/quadruped.urdf
exit codes: 0 ok, 1 the robot file is bad, 2 bad usage."""

INFO_EPILOG = f"""\
Long lists (degrees of freedom, tips, floating and planar joints, mimic rows) show their first
{NAMES_SHOWN} entries and how many more there are; --json lists every one.
example: kinfk info robots/gripper.urdf --json
exit codes: 0 ok, 1 the robot file is bad, 2 bad usage."""


def add_parser(sub: argparse._SubParsersAction) -> None:
    tree = sub.add_parser(
        "tree",
        help="draw the kinematic tree",
        description="Draw the kinematic tree: each link with the joint that carries it, its type, axis and limits.",
        epilog=TREE_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    tree.add_argument("file", metavar="FILE", help="URDF or xacro file, or an installed robot's name (kinfk robots)")
    add_robot_options(tree)
    tree.add_argument(
        "--max-indent",
        type=_levels,
        default=MAX_INDENT,
        metavar="N",
        help=f"indent at most N levels; deeper links show their depth (default {MAX_INDENT})",
    )
    tree.set_defaults(run=run_tree)
    info = sub.add_parser(
        "info",
        help="summarise a robot: root, counts, degrees of freedom, mimic joints",
        description="Summarise a robot: name, root, counts of links and joints by type, degrees of freedom, mimic joints.",
        epilog=INFO_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    info.add_argument("file", metavar="FILE", help="URDF or xacro file, or an installed robot's name (kinfk robots)")
    add_robot_options(info)
    info.add_argument("--json", action="store_true", help="print JSON")
    info.set_defaults(run=run_info)


def _levels(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"'{text}' is not a number of levels; expected an integer >= 0, e.g. 32")
    return value


def tree_lines(robot: Robot, max_indent: int = MAX_INDENT) -> Iterator[str]:
    """The drawing, root first, siblings in file order, one line at a time.

    Iterative: the stack holds one entry per level that still has siblings to draw (an entry is
    dropped when its last sibling is taken), so a chain keeps one entry, not one per link. A line
    at depth d (joints from the root) carries min(d - 1, max_indent) columns of indentation; past
    that the prefix is shared, not grown, so no line or stack entry is longer than the cap.
    """
    children: dict[str, list[Joint]] = {}
    for joint in robot.joints:
        children.setdefault(joint.parent, []).append(joint)
    yield robot.root
    # (siblings, index of the next one to draw, the indentation of their lines, their depth)
    stack: list[tuple[list[Joint], int, str, int]] = [(children[robot.root], 0, "", 1)] if robot.root in children else []
    while stack:
        siblings, k, prefix, depth = stack.pop()
        last = k == len(siblings) - 1
        if not last:
            stack.append((siblings, k + 1, prefix, depth))
        joint = siblings[k]
        marker = f"… (depth {depth}) " if depth - 1 > max_indent else ""
        yield f"{prefix}{marker}{'└── ' if last else '├── '}{joint.child}  ← {joint.name}: {joint_summary(robot, joint)}"
        below = children.get(joint.child)
        if below:
            inner = prefix if depth > max_indent else prefix + ("    " if last else "│   ")
            stack.append((below, 0, inner, depth + 1))


def run_tree(args: argparse.Namespace) -> int:
    robot = load_robot(args)
    print(f"{robot.name}: {len(robot.link_names)} links, {robot.dof} degrees of freedom")
    write_lines(tree_lines(robot, args.max_indent))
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
        "mimic": {
            f: {"leader": m.joint, "multiplier": m.multiplier, "offset": m.offset} for f, m in robot.model.mimic_of.items()
        },
        "floating": list(robot.floating_joints),
        "planar": list(robot.planar_joints),
        "tips": [name for name in robot.link_names if name not in parents],
        "errors": [str(f) for f in robot.findings if f.severity == "error"],
        "warnings": [str(f) for f in robot.findings if f.severity == "warning"],
    }


def shown(names: Sequence[str], limit: int = NAMES_SHOWN) -> str:
    """``a, b, c``, or the first ``limit`` names and ``… and N more (--json lists them all)``."""
    if len(names) <= limit:
        return ", ".join(names)
    return ", ".join(names[:limit]) + f", … and {len(names) - limit:,} more (--json lists them all)"


def run_info(args: argparse.Namespace) -> int:
    robot = load_robot(args)
    rec = info_record(robot)
    if args.json:
        print(json.dumps(rec, indent=2))  # one write: json.dump's many small ones are slow when stdout is unbuffered
        return 0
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
        rows.append(("floating", shown(robot.floating_joints) + "  (set with fk(..., floating={name: T}))"))
    if robot.planar_joints:
        rows.append(("planar", shown(robot.planar_joints) + "  (set with fk(..., planar={name: (u, v, angle)}))"))
    rows.append(("tips", shown(rec["tips"])))  # type: ignore[arg-type]
    if robot.findings:
        counts = Counter(f.severity for f in robot.findings)
        tally = ", ".join(plural(counts[s], s) for s in ("error", "warning", "info") if counts[s])
        rows.append(("findings", f"{tally} (kinfk check {robot.model.file} lists them)"))
    width = max(len(key) for key, _ in rows)
    print("\n".join(f"{key:<{width}}  {value}" for key, value in rows))
    return 0
