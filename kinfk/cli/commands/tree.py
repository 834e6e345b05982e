"""``kinfk tree``: the kinematic tree drawn with ├── / └──.

The output is streamed and memory stays linear in the robot (issue 11: a 100,000-link chain):
the tree is walked with an explicit stack and written line by line, and indentation stops
growing at ``--max-indent`` levels (deeper lines say their depth instead).
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator

from ...errors import printable
from ...model import Joint
from ...numbers import whole
from ...robot import Robot
from ..command import EXIT_BAD_ROBOT, EXIT_OK, EXIT_USAGE, add_command, exit_codes
from ..describe import joint_summary, write_lines
from ..messages import shown
from ..options.robot_file import add_robot_arguments, load_robot

MAX_INDENT = 32  # levels drawn with │ / spaces (128 columns); deeper links carry "… (depth d)" instead

EPILOG = f"""\
Each link is drawn under the link it hangs from, with the joint that carries it:
  LINK  ← JOINT: type, axis, limits (mimics: the leader, multiplier and offset)
Very deep trees: the first {MAX_INDENT} levels are indented (--max-indent N changes it); a link deeper
than that is drawn at that indentation with its depth (joints from the root) before its branch, e.g.
  │   │   … (depth 40) └── link40  ← j40: revolute about +z, [-1, 1] rad
and its parent is the nearest line above it of depth one less. Every line then stays short, so a
100,000-link chain prints in time and memory linear in its size.
--dot writes the tree as Graphviz DOT instead (urdf_to_graphviz's habit): links are boxes, joints
edges labelled with their name and the words above, fixed joints dashed; every name is quoted and
escaped, so no name can change the graph. To draw it: ... --dot | dot -Tpdf -o robot.pdf
examples:
  kinfk tree robots/quadruped.urdf
  kinfk tree robots/ur5.urdf --dot
{exit_codes(EXIT_OK, EXIT_BAD_ROBOT, EXIT_USAGE)}"""


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = add_command(
        sub,
        "tree",
        run,
        help="draw the kinematic tree",
        description="Draw the kinematic tree: each link with the joint that carries it, its type, axis and limits.",
        epilog=EPILOG,
    )
    add_robot_arguments(parser)
    parser.add_argument(
        "--max-indent",
        type=_levels,
        default=MAX_INDENT,
        metavar="N",
        help=f"indent at most N levels; deeper links show their depth (default {MAX_INDENT})",
    )
    parser.add_argument("--dot", action="store_true", help="write Graphviz DOT instead: links as nodes, joints as labelled edges")


def _levels(text: str) -> int:
    value = whole(text)  # the one number grammar: int() took ' 3 ', '3_2' and Arabic-Indic digits
    if value is None:
        raise argparse.ArgumentTypeError(f"'{shown(text)}' is not a number of levels; expected an integer >= 0, e.g. 32")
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


def dot_id(text: str) -> str:
    """``text`` as a DOT quoted string no name can break out of: a quote is escaped (``\\"``, the one
    escape of DOT's quoted strings) and a backslash doubled (the lexer keeps a pair whole, so a
    name ending in a backslash cannot escape the closing quote, and a label's ``\\n`` or ``\\N`` cannot
    be spelled by a name: Graphviz draws a pair as one backslash). Then a control, bidi or
    invisible character is written as its escape (:func:`printable`, with one backslash: the DOT
    text is read in terminals too), so distinct names stay distinct
    (graphviz.org/doc/info/lang.html; lib/cgraph/scan.l)."""
    return '"' + printable(text.replace("\\", "\\\\").replace('"', '\\"'), None) + '"'


def dot_lines(robot: Robot) -> Iterator[str]:
    """The tree as a Graphviz digraph, one statement a line: every link a box (root first, then
    depth first), every joint an edge parent -> child labelled ``name`` and its summary (fixed
    joints dashed). Linear in the robot, as :func:`tree_lines` is."""
    yield f"digraph {dot_id(robot.name)} {{"
    yield "  node [shape=box];"
    for link in robot.link_names:
        yield f"  {dot_id(link)};"
    for joint in robot.joints:
        label = dot_id(joint.name)[:-1] + "\\n" + dot_id(joint_summary(robot, joint))[1:]  # two lines
        style = ", style=dashed" if joint.type == "fixed" else ""
        yield f"  {dot_id(joint.parent)} -> {dot_id(joint.child)} [label={label}{style}];"
    yield "}"


def run(args: argparse.Namespace) -> int:
    robot = load_robot(args)
    if args.dot:
        write_lines(dot_lines(robot))
        return EXIT_OK
    print(f"{printable(robot.name)}: {len(robot.link_names)} links, {robot.dof} degrees of freedom")
    write_lines(tree_lines(robot, args.max_indent))
    return EXIT_OK
