"""kinfk's part of the browser page: the joint panel's script and style, and what Python tells it.

The page is meshcat's, with kinfk's script (``kinematics.js``, ``page.js``) and style (``page.css``)
put in before meshcat's viewer is created; the live server serves it (:func:`index_html`) and
:meth:`Viewer.static_html` writes it (:func:`inject`). Python talks to the script through meshcat's
own channel: a ``set_property`` on a path under ``/kinfk-page/`` (:func:`send`), which the script
takes before meshcat sees it. meshcat's bridge keeps the last message of each path and replays it
to a page that connects later and into static pages, so every page gets the same state.

The messages (plain msgpack values, matrices row-major, radians and metres):

- ``chain``: the kinematic tree as :func:`chain` describes it, for the page to evaluate
  ``T_root_child = T_root_parent · C_i · M_i(φ_i)`` when a slider moves;
- ``q``: the configuration (``joint_names`` order), the one the view started with (for Reset)
  and each free joint's ``T_parent_child``, all as the core computed them;
- ``findings``: lines as ``kinfk check`` prints them; ``error``: a load error or None;
- ``ik``: robot.ik's answer to the page's drag (:mod:`kinfk.view.drag`), sent only to the page
  that asked, never kept for replay.

The page asks Python one thing, on the same websocket: the joints for a dragged link's pose
(``{"kinfk": "ik", "request": ...}``, :mod:`kinfk.view.drag`; :meth:`Server.answer
<kinfk.view.server.Server.answer>` routes it).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import Any

import meshcat.commands
import meshcat.path
import numpy as np
from meshcat.servers import zmqserver

from ..errors import printable
from ..robot import Robot
from ..urdf.read_options import ReadOptions
from . import command

PAGE_ROOT = "kinfk-page"  # scene path of the messages to the page's script (never drawn)
SCRIPTS = ("kinematics.js", "drag.js", "page.js")  # in this order: page.js uses the other two
STYLE = "page.css"
_VIEWER_MADE = "new MeshCat.Viewer("  # the page's own script creates the viewer with this
# How the page moves each joint type; floating and planar joints are "free": held at the
# T_parent_child Python sends (the page has no sliders for them).
_KINDS = {"revolute": "revolute", "continuous": "revolute", "prismatic": "prismatic", "fixed": "fixed"}


class _PageMessage:
    """A meshcat command the page's script takes: ``set_property`` of ``value`` on ``/kinfk-page/<name>``."""

    def __init__(self, name: str, value: Any) -> None:
        self.path = meshcat.path.Path((PAGE_ROOT, name))
        self.value = value

    def lower(self) -> dict[str, Any]:
        return {"type": "set_property", "path": self.path.lower(), "property": "value", "value": self.value}


def send(window: Any, name: str, value: Any) -> None:
    """Send ``value`` to the page as message ``name`` (meshcat's ``ViewerWindow``; blocks until sent).

    The bridge appends every property it is sent to the path's list and replays the whole list to
    a page that connects later: deleting the path first keeps one message per path, the last."""
    message = _PageMessage(name, value)
    window.send(meshcat.commands.Delete(message.path))
    window.send(message)


def rows(T: np.ndarray) -> list[float]:
    """A (4, 4) matrix as 16 floats, row by row."""
    return [float(v) for v in np.asarray(T, dtype=float).reshape(16)]


def chain(
    robot: Robot,
    generation: int,
    node_paths: Mapping[str, Sequence[str]],
    corners: Mapping[str, Sequence[np.ndarray]],
    options: ReadOptions | None = None,
) -> dict[str, Any]:
    """The ``chain`` message: everything the page needs to pose ``robot`` itself.

    ``links`` in ``robot.link_names`` order (root first, topological), each with its scene path,
    parent index (-1 for the root), its joint's ``C`` (16 floats, row-major), unit ``axis``,
    ``kind`` (revolute, prismatic, fixed or free), and ``phi = scale * q[index] + shift`` (index -1:
    no column of q), where ``index``, ``scale`` and ``shift`` come from ``robot.model.mimic_of``
    (a mimic follower reads its leader's column; chains of mimics are folded there already);
    ``corners``: the bounding-box corners (k, 3) of its drawn parts in the link frame, flattened.
    ``joints``: one slider per name of ``robot.joint_names`` with its type and limits (None: unbounded).
    ``command``: the quoted words of the ``kinfk pose`` command line (:mod:`kinfk.view.command`):
    ``head`` (``kinfk pose FILE`` and how ``options`` read it; ``ik_head`` the same for ``kinfk ik``), ``links`` (``--link NAME`` per link)
    and ``joints`` (``-q NAME`` per joint, for the page to append ``=VALUE``).
    """
    model = robot.model
    read = ReadOptions() if options is None else options
    position = {name: k for k, name in enumerate(robot.link_names)}
    column = {name: i for i, name in enumerate(robot.joint_names)}
    links: list[dict[str, Any]] = [{}] * len(robot.link_names)
    links[0] = _link(model.root, -1, "fixed", np.eye(4), np.zeros(3), -1, 0.0, 0.0, None)
    for joint in robot.joints:
        mimic = model.mimic_of.get(joint.name)
        leader, multiplier, offset = (mimic.joint, mimic.multiplier, mimic.offset) if mimic else (joint.name, 1.0, 0.0)
        kind = _KINDS.get(joint.type, "free")
        index = column.get(leader, -1) if kind in ("revolute", "prismatic") else -1
        links[position[joint.child]] = _link(
            joint.child, position[joint.parent], kind, joint.origin, joint.axis, index, multiplier, offset, joint.name
        )
    for link in links:
        link["path"] = list(node_paths[link["name"]])
        link["shown"] = printable(link["name"])  # as kinfk pose prints it in the readout
        link["corners"] = [float(v) for c in corners.get(link["name"], ()) for v in np.asarray(c, dtype=float).reshape(-1)]
    return {
        "generation": generation,
        "robot": robot.name,
        "file": printable(model.file),  # shown on the page; msgpack refuses a non-UTF-8 name's surrogates
        "root": robot.root,
        "root_shown": printable(robot.root),
        "links": links,
        "joints": [_slider(robot, name) for name in robot.joint_names],
        "free": [{"name": j.name, "type": j.type} for j in robot.joints if _KINDS.get(j.type) is None],
        "command": {
            "head": command.head(model, read),
            "ik_head": command.head(model, read, "ik"),  # the drag's kinfk ik line (kinfk/view/drag.js)
            "links": command.names(robot.link_names, "--link"),
            "joints": command.names(robot.joint_names, "-q"),
        },
    }


def _link(
    name: str,
    parent: int,
    kind: str,
    C: np.ndarray,
    axis: np.ndarray,
    index: int,
    scale: float,
    shift: float,
    joint: str | None,
) -> dict[str, Any]:
    return {
        "name": name, "parent": parent, "kind": kind, "C": rows(C), "axis": [float(v) for v in axis],
        "index": index, "scale": float(scale), "shift": float(shift), "joint": joint,
    }  # fmt: skip


def _slider(robot: Robot, name: str) -> dict[str, Any]:
    joint = robot.joint(name)
    limit = joint.limit
    lower = None if limit is None or limit.lower is None else float(limit.lower)
    upper = None if limit is None or limit.upper is None else float(limit.upper)
    return {"name": name, "type": joint.type, "lower": lower, "upper": upper}


def _asset(name: str) -> str:
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


@functools.cache
def _head() -> str:
    """The ``<style>`` and ``<script>`` elements kinfk adds to meshcat's page."""
    scripts = "\n".join(_asset(name) for name in SCRIPTS)
    style = _asset(STYLE)
    assert "</script" not in scripts.lower() and "</style" not in style.lower(), "an asset would end its element early"
    return f'<style id="kinfk-style">\n{style}</style>\n<script id="kinfk-script">\n{scripts}</script>\n'


def inject(html: str) -> str:
    """meshcat's page ``html`` with kinfk's style and script just before the script that creates
    meshcat's viewer (so the script's hook on the viewer's commands is in place before the first one)."""
    made = html.find(_VIEWER_MADE)
    start = html.rfind("<script", 0, made) if made >= 0 else -1
    assert start >= 0, "meshcat's page no longer creates its viewer in an inline <script>; kinfk.view.page needs updating"
    return html[:start] + _head() + html[start:]


@functools.cache
def index_html() -> str:
    """The live page: meshcat's ``index.html`` (which loads ``main.min.js`` next to it) with kinfk's part."""
    return inject((Path(zmqserver.VIEWER_ROOT) / zmqserver.VIEWER_HTML).read_text(encoding="utf-8"))
