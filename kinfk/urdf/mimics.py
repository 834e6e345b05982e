"""``<mimic>`` chains -> each follower's independent leader, multiplier and offset, with findings.

Linear in the number of joints, whatever the chains: each joint's fold is worked out once and
reused by its followers (a chain of 5,000 mimics once took 249 s, looked up anew from every
follower), a cycle is found in the same walk, and a finding names at most :data:`SHOWN_CYCLE`
joints of a cycle (one finding per joint of the cycle, so naming all would be quadratic).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from ..model import ONE_DOF_TYPES, Joint, Mimic


def pinocchio_mimics(
    root: str, children: dict[str, list[Joint]], mimic_of: Mapping[str, Mimic], report: Callable[..., None]
) -> None:
    """Valid mimics that pinocchio (3.x, 4.x) refuses to build, measured: a follower it reaches
    before its leader (it walks the tree depth first, each link's child joints in byte order of
    their names, as urdfdom's std::map keeps them), a mimic of a mimic, and a mimic between a
    continuous joint and one that is not (continuous joints take two numbers there)."""
    if not mimic_of:  # only a follower is reported: without one the walk has nothing to find
        return
    by_name = {j.name: j for joints in children.values() for j in joints}
    seen: set[str] = set()
    stack = sorted(children.get(root, []), key=lambda j: j.name, reverse=True)
    while stack:
        joint = stack.pop()
        mimic = joint.mimic
        if joint.name in mimic_of and mimic is not None:
            leader = by_name[mimic.joint]
            reason = None
            if leader.mimic is not None:
                reason = f"mimics '{leader.name}', itself a mimic: pinocchio refuses a mimic of a mimic"
            elif leader.name not in seen:
                reason = f"pinocchio reaches it before its leader '{leader.name}' and refuses the file"
            elif (leader.type == "continuous") != (joint.type == "continuous"):
                reason = f"a {joint.type} joint mimics the {leader.type} joint '{leader.name}', which pinocchio refuses"
            if reason:
                report(
                    "mimic-portability",
                    mimic.line or joint.line,
                    f"joint '{joint.name}'",
                    reason,
                    "kinfk reads it; for pinocchio, follow an independent joint it visits first (depth first, siblings by name)",
                )
        seen.add(joint.name)
        stack.extend(sorted(children.get(joint.child, []), key=lambda j: j.name, reverse=True))


def resolve_mimics(joints: dict[str, Joint], report: Callable[..., None], close: Callable[[str], str]) -> dict[str, Mimic]:
    """Fold mimic chains: follower -> ``Mimic(independent leader, multiplier, offset)``. Iterative,
    cycle-safe and linear: each joint's fold is worked out once (:func:`_fold`) and reused by every
    follower of it, so a chain of n mimics costs n steps, not n².

    A mimic on a fixed joint has nothing to move (reduced models keep them after fixing a
    gripper): it is ignored with a warning; one on a floating or planar joint is ignored with an
    error that does not block. A mimic of an undefined joint, or of one that is not a 1-DoF joint,
    is read as urdfdom reads it, which never looks the leader up: the joint is an independent one,
    its own followers follow it, and the error does not block. Each broken link of a chain is reported once, on the joint
    whose own ``<mimic>`` is broken; ``close`` gives the hint for an undefined leader.
    """
    folds = _fold(joints)
    resolved: dict[str, Mimic] = {}
    for joint in joints.values():
        if joint.mimic is None:
            continue
        what, line = f"joint '{joint.name}'", joint.mimic.line or joint.line
        if joint.type == "fixed":
            report(
                "mimic-on-fixed", line, what, "a fixed joint has <mimic>; it is ignored", "remove it or make the joint movable"
            )
            continue
        if joint.type not in ONE_DOF_TYPES:
            report(
                "mimic-joint-type",
                line,
                what,
                f"a {joint.type} joint cannot mimic; <mimic> is ignored",
                "mimic applies to revolute, continuous and prismatic joints",
            )
            continue
        leader = joints.get(joint.mimic.joint)
        if leader is None:
            report(
                "mimic-undefined",
                line,
                what,
                f"mimics joint '{joint.mimic.joint}', which is not defined; it is read as an independent joint",
                close(joint.mimic.joint),
            )
        elif leader.name != joint.name and leader.type not in ONE_DOF_TYPES:
            report(
                "mimic-leader-type",
                line,
                what,
                f"mimics the {leader.type} joint '{leader.name}'; it is read as an independent joint",
                "expected a revolute, continuous or prismatic leader",
            )
        elif leader.name != joint.name and (leader.type == "prismatic") != (joint.type == "prismatic"):
            report(
                "mimic-type-mismatch",
                line,
                what,
                f"a {joint.type} joint mimics the {leader.type} joint '{leader.name}'",
                "radians and metres are mixed; check the multiplier",
            )
        fold = folds.get(joint.name)
        if isinstance(fold, Mimic):
            resolved[joint.name] = Mimic(fold.joint, fold.multiplier, fold.offset, joint.mimic.line)
        elif isinstance(fold, tuple):  # on a cycle: the loop closes at this joint, so it is reported here
            kind = "itself" if fold[0] == 1 else "a cycle: " + " -> ".join(fold[1])
            report("mimic-cycle", line, what, f"mimics {kind}", "a mimic chain must end at an independent joint")
    return resolved


_Fold = Mimic | tuple[int, tuple[str, ...]] | None  # folded; on a cycle (its length, the names shown); broken


def _fold(joints: dict[str, Joint]) -> dict[str, _Fold]:
    """Each 1-DoF joint with a ``<mimic>`` -> its fold: ``Mimic(leader, m, o)`` when its chain ends at
    an independent joint (value = m * value(leader) + o); for a joint on a mimic cycle, the cycle's
    length and the names to show, from the joint round to it again; None when the chain breaks (a
    leader that does not move, or a cycle further down). A joint whose leader is undefined ends its
    chain as an independent joint does (urdfdom reads it as one). One walk per chain: a joint met
    again is looked up, and a joint met again in the same walk closes a cycle."""
    folds: dict[str, _Fold] = {}
    for start in joints.values():
        if start.mimic is None:  # no chain starts here (one through it is folded from its follower)
            continue
        path: list[tuple[Joint, Mimic]] = []  # the joints walked, each with its own <mimic>
        on_path: dict[str, int] = {}
        joint = start
        end: _Fold = None
        while joint.mimic is not None and joint.type in ONE_DOF_TYPES and _leads(joints.get(joint.mimic.joint)):
            if joint.name in folds:
                end = folds[joint.name]
                break
            if joint.name in on_path:  # a cycle: the joints from here on are on it, the ones before lead to it
                cycle = [j for j, _ in path[on_path[joint.name] :]]
                for k, member in enumerate(cycle):
                    folds[member.name] = (len(cycle), _cycle_names(cycle, k))
                del path[on_path[joint.name] :]
                break
            on_path[joint.name] = len(path)
            path.append((joint, joint.mimic))
            joint = joints[joint.mimic.joint]
        else:
            if joint.type in ONE_DOF_TYPES:  # an independent joint ends the chain (or one whose leader cannot lead)
                end = Mimic(joint.name)
        for follower, mimic in reversed(path):  # value(follower) = m * value(leader) + o, value(leader) = M * value(end) + O
            if isinstance(end, Mimic):
                m = mimic.multiplier
                end = Mimic(end.joint, m * end.multiplier, m * end.offset + mimic.offset)
            else:
                end = None  # leads into a broken chain or a cycle: reported where it breaks
            folds[follower.name] = end
    return folds


def _leads(leader: Joint | None) -> bool:
    """Whether a ``<mimic>`` of ``leader`` is followed: an undefined leader or one that is not a
    1-DoF joint makes its follower an independent joint (urdfdom never reads <mimic>)."""
    return leader is not None and leader.type in ONE_DOF_TYPES


SHOWN_CYCLE = 12  # joints of a mimic cycle a finding names; a longer one is named by its ends


def _cycle_names(cycle: list[Joint], k: int) -> tuple[str, ...]:
    """The names of ``cycle`` from its ``k``-th joint round to it again, as a finding shows them: all
    of them, or for a long cycle the first and last few around a "..." (one finding per joint of a
    cycle of n joints, so naming all of them would be n² in the file's length)."""
    n = len(cycle)
    if n <= SHOWN_CYCLE:
        return (*(cycle[(k + i) % n].name for i in range(n)), cycle[k].name)
    half = SHOWN_CYCLE // 2
    head = [cycle[(k + i) % n].name for i in range(half)]
    tail = [cycle[(k + i) % n].name for i in range(n - half + 1, n)]
    return (*head, f"... ({n - SHOWN_CYCLE + 1} more joints)", *tail, cycle[k].name)
