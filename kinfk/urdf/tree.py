"""Links and joints -> a validated kinematic tree in topological order.

Everything here is iterative (no recursion), so a 5,000-link chain is as easy as a 5-link one.
Structural problems (duplicate names, undefined links, two parents, cycles, several roots, bad
mimics) are collected as findings, never raised.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence

from ..catalogue import finding
from ..errors import CloseMatches, Finding, Location
from ..model import ONE_DOF_TYPES, Joint, Link, RobotModel
from .findings import Findings
from .mimics import pinocchio_mimics, resolve_mimics

CUTOFF = 0.6  # difflib's ratio a suggestion needs (get_close_matches' default)


def build_model(
    name: str, file: str, links: Sequence[Link], joints: Sequence[Joint], structure: bool = True
) -> tuple[RobotModel | None, list[Finding]]:
    """The tree formed by ``links`` and ``joints`` and every finding about it.

    The model is None when there is an error. With ``structure`` False (a joint could not be read
    at all) roots and cycles are not checked: the missing joint would make them up.
    """
    findings = Findings()
    close = _Suggestions()

    def report(code: str, line: int, element: str, message: str, hint: str = "") -> None:
        findings.add(finding(code, Location(file, line, element), message, hint))

    link_by_name: dict[str, Link] = {}
    for link in links:
        if link.name in link_by_name:
            first = link_by_name[link.name].line
            report(
                "link-duplicate",
                link.line,
                f"link '{link.name}'",
                f"link '{link.name}' is defined twice",
                f"first at line {first}",
            )
        elif link.name:
            link_by_name[link.name] = link
    implicit = _implicit_root(link_by_name, joints)
    if implicit is not None:
        joint = next(j for j in joints if j.parent == implicit)
        report(
            "link-implicit-root",
            joint.line,
            f"joint '{joint.name}'",
            f"parent link '{implicit}' is not defined; kinfk takes it as the root, as yourdfpy and Drake do",
            f'define it: <link name="{implicit}"/> (urdfdom and pinocchio refuse the file)',
        )
        link_by_name = {implicit: Link(implicit), **link_by_name}
    joint_by_name: dict[str, Joint] = {}
    parent_joint: dict[str, Joint] = {}
    for joint in joints:
        what = f"joint '{joint.name}'"
        if joint.name in joint_by_name:
            first = joint_by_name[joint.name].line
            report("joint-duplicate", joint.line, what, f"joint '{joint.name}' is defined twice", f"first at line {first}")
            continue
        joint_by_name[joint.name] = joint
        for role, ref in (("parent", joint.parent), ("child", joint.child)):
            if ref not in link_by_name:
                hint = close(ref, link_by_name, "link") if findings.wanted("link-undefined", True) else ""
                report("link-undefined", joint.line, what, f"{role} link '{ref}' is not defined", hint)
        if joint.parent == joint.child:
            report(
                "joint-self",
                joint.line,
                what,
                f"parent and child are the same link '{joint.child}'",
                "expected two different links",
            )
        elif joint.child in parent_joint:
            other = parent_joint[joint.child]
            report(
                "link-two-parents",
                joint.line,
                what,
                f"link '{joint.child}' already has parent joint '{other.name}' (line {other.line})",
                "a link has at most one parent joint",
            )
        else:
            parent_joint[joint.child] = joint

    children: dict[str, list[Joint]] = {}
    for joint in parent_joint.values():
        children.setdefault(joint.parent, []).append(joint)
    roots = [link for link in link_by_name.values() if link.name not in parent_joint]
    order = _depth_first(roots[0].name, children) if roots else []
    if structure and not findings.blocking:  # after a naming error, roots and cycles would be made up
        if len(roots) > 1:
            names = ", ".join(f"'{r.name}'" for r in roots[:6]) + (", ..." if len(roots) > 6 else "")
            report(
                "tree-several-roots",
                roots[1].line,
                f"link '{roots[1].name}'",
                f"robot has {len(roots)} root links ({names})",
                "expected exactly one link without a parent joint",
            )
        reached = {roots[0].name} | {j.child for j in order} if roots else set()
        for cycle in _cycles([n for n in link_by_name if n not in reached], parent_joint):
            closing = parent_joint[cycle[0]]
            path = " -> ".join([*cycle, cycle[0]])
            report(
                "tree-cycle",
                closing.line,
                f"joint '{closing.name}'",
                f"links form a cycle: {path}",
                "a kinematic tree has no loops",
            )

    mimic_of = resolve_mimics(
        joint_by_name,
        report,
        lambda name: close(name, joint_by_name, "joint") if findings.wanted("mimic-undefined", True) else "",
    )
    if not roots or findings.blocking:
        return None, findings.merged()
    pinocchio_mimics(roots[0].name, children, mimic_of, report)
    independent = tuple(j.name for j in joints if j.type in ONE_DOF_TYPES and j.name not in mimic_of)
    model = RobotModel(name, file, roots[0].name, tuple(link_by_name.values()), tuple(order), independent, mimic_of)
    return model, findings.merged()


def _implicit_root(link_by_name: dict[str, Link], joints: Sequence[Joint]) -> str | None:
    """The one undefined link that only ever is a parent, when no defined link is a root: it is
    then the root of the tree (Drake's ``world``; yourdfpy reads any such name so). None otherwise:
    an undefined link anywhere else is an error that leaves the tree undefined."""
    children = {j.child for j in joints}
    undefined = {j.parent for j in joints if j.parent not in link_by_name} - children
    if len(undefined) != 1 or any(name not in children for name in link_by_name):
        return None
    return undefined.pop()


class _Suggestions:
    """The "did you mean" hints for the misspelt names of one file, sharing one bounded budget of
    work (:class:`kinfk.errors.CloseMatches`): thousands of wrong names among thousands of similar
    ones would take hours; once it is spent the hint names only what was expected."""

    def __init__(self) -> None:
        self.close = CloseMatches()

    def __call__(self, name: str, valid: Collection[str], kind: str) -> str:
        best = self.close(name, valid, n=1, cutoff=CUTOFF)
        return f"did you mean '{best[0]}'?" if best else f"expected the name of a <{kind}>"


def _depth_first(root: str, children: dict[str, list[Joint]]) -> list[Joint]:
    """Joints in depth-first preorder from ``root``, siblings in file order (iterative)."""
    order: list[Joint] = []
    stack = list(reversed(children.get(root, [])))
    while stack:
        joint = stack.pop()
        order.append(joint)
        stack.extend(reversed(children.get(joint.child, [])))
    return order


def _cycles(unreached: list[str], parent_joint: dict[str, Joint]) -> list[list[str]]:
    """With one parent per link, every link not reachable from the root leads up into a cycle
    (or to another root). Each cycle is reported once, as the links in parent -> child order."""
    cycles: list[list[str]] = []
    done: set[str] = set()
    for start in unreached:
        path: list[str] = []
        on_path: dict[str, int] = {}
        node: str | None = start
        while node is not None and node not in done and node not in on_path:
            on_path[node] = len(path)
            path.append(node)
            joint = parent_joint.get(node)
            node = joint.parent if joint else None
        if node is not None and node in on_path:
            cycles.append(list(reversed(path[on_path[node] :])))
        done.update(path)
    return cycles
