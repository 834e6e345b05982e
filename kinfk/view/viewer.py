"""The meshcat adapter: poses in, scene out. No kinematics of its own (poses come from Robot.fk).

meshcat's own server binds every interface and is started as a subprocess that outlives its
parent when killed. Here its bridge runs in-process (:mod:`kinfk.view.server`): it starts in
milliseconds, answers only to the address it printed, and dies with the process.

The page (:mod:`kinfk.view.page`) has a slider per joint: it is handed the chain and evaluates it
itself, so sliders move the robot in a static page too; :meth:`Viewer.update` moves robot and sliders.
On a served page the selected link has a drag handle: the page asks this process for the joints
(:mod:`kinfk.view.drag`, robot.ik), the one computation done here for it.

>>> viewer = kinfk.view.Viewer(robot)  # prints nothing; viewer.url is the page to open
>>> viewer.update(q)                    # first call sends geometry, later calls only transforms
>>> viewer                              # in Jupyter: the live page inline (viewer.show(static=True): a snapshot)
"""

from __future__ import annotations

import contextlib
import html
import io
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import meshcat
import meshcat.visualizer
import numpy as np

from .. import transforms
from ..errors import ConfigurationError
from ..robot import Robot
from ..urdf.read_options import ReadOptions
from . import drag, markers, page
from .mesh_geometry import MeshGeometry
from .offline import OfflineWindow
from .scene import Part, link_parts
from .server import Server

if TYPE_CHECKING:
    from numpy.typing import ArrayLike


ROOT = "kinfk"  # scene path under which every link sits
NOTEBOOK_HEIGHT = 480  # pixels of the page shown inline in a notebook


class _Window(meshcat.visualizer.ViewerWindow):
    """meshcat's client side, closing the ZeroMQ socket it replaces (its __init__ connects twice
    and leaves the first socket to the garbage collector)."""

    def connect_zmq(self) -> None:
        previous = getattr(self, "zmq_socket", None)
        super().connect_zmq()
        if previous is not None:
            previous.close(linger=0)


class Viewer:
    """A robot drawn in meshcat, with a slider per joint. ``update(q)`` poses it; ``url`` is where to look.

    Args:
        robot: the robot to draw.
        host, port: where the web page is served (loopback by default; ``port`` None picks 7000 or
            the next free one).
        collision: draw collision geometry instead of visuals.
        frames: draw an axis triad at every link frame and each joint's axis as an arrow.
        options: how the robot was read: where mesh files are looked for and may be read from
            (the ``packages``, ``package_dirs``, ``mesh_dirs`` and ``trust_meshes`` of a
            :class:`kinfk.ReadOptions`, e.g. ``ReadOptions.of(package_dirs=["src"])``; None: the
            defaults, only the robot's own tree and its packages' folders: :mod:`kinfk.urdf.meshes`),
            and what the page's ``kinfk pose`` command line repeats (xacro arguments, packages).
        serve: False keeps the scene in this process and serves nothing (no port is bound, no
            thread started): :meth:`static_html` is then the only page, and :attr:`url` an error.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        host: str = "127.0.0.1",
        port: int | None = None,
        collision: bool = False,
        frames: bool = False,
        options: ReadOptions | None = None,
        serve: bool = True,
    ) -> None:
        options = ReadOptions() if options is None else options
        self.robot = robot
        self.warnings: list[str] = []
        self._server = Server(host, port) if serve else None
        window: _Window | OfflineWindow
        if self._server is None:
            window = OfflineWindow()
        else:
            try:
                with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL itself
                    window = _Window(self._server.zmq_url, start_server=False, server_args=[])
            except BaseException:
                self._server.close()
                raise
        self._vis = meshcat.Visualizer(window=window)
        self._options = (collision, frames, options)
        self._drawn = False
        self._sent: dict[tuple[str, str], object] = {}  # (link, part) scene path -> what is drawn there
        self._generation = 0  # counts the robots drawn; the page matches q to its chain by it
        self._q: dict[str, float] = {}  # the last configuration sent, by joint name
        self._start: dict[str, float] | None = None  # the first one: the page's Reset
        self._free: tuple[dict[str, Any], dict[str, Any]] = ({}, {})  # floating and planar values last given
        self._playing = False  # a trajectory is on the page (animate)
        self._answering: tuple[Robot, int] = (robot, 0)  # the robot drawn and its generation, together
        if self._server is not None:
            self._server.answer("ik", self._answer_ik)

    def _answer_ik(self, request: Any) -> dict[str, Any]:
        """The page's drag handle (on the server's worker thread): robot.ik for the robot drawn,
        its free joints where :meth:`update` put them."""
        robot, generation = self._answering
        floating, planar = self._free
        return drag.answer(robot, generation, request, floating, planar)

    def _node(self, link: str) -> meshcat.Visualizer:
        """The scene node of ``link``: one node under ROOT whatever the name (meshcat splits a path at
        ``/`` and restarts it at an empty part, so ``arm/tool`` would sit inside ``arm``'s node,
        moved by it, and ``/tool`` outside ROOT)."""
        return self._vis[ROOT][link.replace("%", "%25").replace("/", "%2F")]

    @property
    def url(self) -> str:
        """The page showing the robot (on loopback unless another host was asked for).

        Raises:
            ConfigurationError: the viewer serves no page (``serve=False``).
        """
        if self._server is None:
            raise ConfigurationError("this Viewer serves no page (serve=False); static_html() is its page")
        return self._server.web_url

    def draw(self) -> None:
        """Send every link's geometry and the chain to the page once (done by the first :meth:`update`).

        After :meth:`set_robot` only what changed is sent again: a part (visual, frame triad or
        axis arrow) whose geometry, material and placement are those already drawn at its scene
        path stays as it is (a mesh file is one geometry object while it is unchanged on disk), and
        the paths the new robot no longer has are deleted. A Panda whose URDF was edited redraws
        without sending its meshes again."""
        if self._drawn:
            return
        collision, frames, options = self._options
        search, access = options.search(), options.mesh_access  # a new search: the files may have changed
        if not self._sent:
            self._vis[ROOT].delete()
        wanted: dict[tuple[str, str], tuple[Part | None, object]] = {}
        corners: dict[str, list[np.ndarray]] = {}
        for link in self.robot.model.links:
            for part in link_parts(self.robot.model, link, collision, search, self.warnings, access):
                wanted[(link.name, part.name)] = (part, _key(part))
                corners.setdefault(link.name, []).append(part.corners_link)
        size = markers.extent(self.robot.fk(np.zeros(self.robot.dof)), corners) if frames else 0.0
        if frames:
            for link in self.robot.model.links:
                wanted[(link.name, "frame")] = (None, ("triad", size))
            for joint in self.robot.joints:
                if joint.dof == 1 or joint.type == "planar":
                    arrow = markers.axis_rod(joint.axis, size)
                    wanted[(joint.child, arrow.name)] = (arrow, _key(arrow))
        links = set(self.robot.link_names)
        for gone, name in [path for path in self._sent if path not in wanted]:
            node = self._node(gone)
            (node if gone not in links else node[name]).delete()
        for path, (drawn, key) in wanted.items():
            if self._sent.get(path) == key:
                continue
            if drawn is None:
                self._node(path[0])[path[1]].set_object(markers.triad(size))
            else:
                _send(self._node(path[0]), drawn)
        self._sent = {path: key for path, (_, key) in wanted.items()}
        self._generation += 1
        self._answering = (self.robot, self._generation)
        paths = {name: self._node(name).path.entries for name in self.robot.link_names}
        page.send(self._vis.window, "chain", page.chain(self.robot, self._generation, paths, corners, options))
        self._drawn = True

    def update(
        self,
        q: ArrayLike | Mapping[str, ArrayLike],
        *,
        floating: Mapping[str, ArrayLike] | None = None,
        planar: Mapping[str, ArrayLike] | None = None,
    ) -> None:
        """Pose the robot at ``q`` (as for :meth:`Robot.fk`, one configuration); the page's sliders follow.

        The first call sends the geometry; it is also the configuration the page's Reset returns to.

        Raises:
            ConfigurationError, UnknownNameError: as :meth:`Robot.fk`; also for a batch of configurations.
        """
        poses = self.robot.fk(q, floating=floating, planar=planar)
        if next(iter(poses.values())).ndim != 2:
            raise ConfigurationError("Viewer.update takes one configuration; use animate() for a sequence")
        self._free = (dict(floating or {}), dict(planar or {}))
        self._show(self._named(q), poses)
        if self._playing:  # the page shows q now, not a frame of the trajectory
            page.send(self._vis.window, "trajectory", None)
            self._playing = False

    def _named(self, q: ArrayLike | Mapping[str, ArrayLike]) -> dict[str, float]:
        """``q`` (already accepted by Robot.fk) as joint name -> value."""
        if isinstance(q, Mapping):
            return {name: float(np.asarray(q[name])) for name in self.robot.joint_names}
        return dict(zip(self.robot.joint_names, (float(v) for v in np.asarray(q, dtype=float).reshape(-1)), strict=True))

    def _show(self, q: dict[str, float], poses: Mapping[str, np.ndarray], keep: bool = False) -> None:
        """Send ``poses`` (Robot.fk at ``q``) and ``q`` to the page (``keep``: the page keeps its own
        slider values for the joints it already had)."""
        self.draw()
        for link in self.robot.link_names:
            self._node(link).set_transform(poses[link])
        self._q = q
        if self._start is None:
            self._start = dict(q)
        free = {j.child: page.rows(transforms.inverse(poses[j.parent]) @ poses[j.child]) for j in self._free_joints()}
        names = self.robot.joint_names
        message = {
            "generation": self._generation,
            "q": [q[name] for name in names],
            "start": [self._start.get(name, 0.0) for name in names],
            "free": free,
            "keep": keep,
        }
        page.send(self._vis.window, "q", message)

    def _free_joints(self) -> list[Any]:
        return [j for j in self.robot.joints if j.type in ("floating", "planar")]

    def animate(
        self,
        qs: ArrayLike,
        fps: float = 30.0,
        *,
        floating: Mapping[str, ArrayLike] | None = None,
        planar: Mapping[str, ArrayLike] | None = None,
    ) -> None:
        """Send the sequence ``qs`` (N, dof) for the page to play at ``fps`` or step through with its
        frame slider; the page opens at the first frame (the robot, its sliders and its readout),
        which Reset returns to when it is the first configuration shown.

        The page poses the chain at each frame itself (no meshcat animation: that one moved the
        drawing but not the sliders, and ended on the last frame)."""
        if not (np.isfinite(fps) and fps > 0):
            raise ConfigurationError(f"fps {fps}: expected frames per second > 0, e.g. 30")
        qs = np.atleast_2d(np.asarray(qs, dtype=float))
        poses = self.robot.fk(qs, floating=floating, planar=planar)
        self.draw()
        frames = next(iter(poses.values())).shape[0]
        free = [
            {j.child: page.rows(transforms.inverse(poses[j.parent][i]) @ poses[j.child][i]) for j in self._free_joints()}
            for i in range(frames)
        ] if self._free_joints() else []  # fmt: skip
        self._free = ({}, {})  # the page holds free joints where each frame has them
        self._show(self._named(qs[0]), {link: Ts[0] for link, Ts in poses.items()})
        message = {"generation": self._generation, "fps": float(fps), "q": qs.tolist(), "free": free}
        page.send(self._vis.window, "trajectory", message)
        self._playing = True

    def set_robot(self, robot: Robot, findings_text: Sequence[str] = ()) -> None:
        """Draw ``robot`` instead of the current one (same server, page and options), e.g. after its
        file changed on disk; the open pages redraw without reloading.

        Joints keep their values by name: an open page keeps its sliders' current values (moved by
        the user or not) for the joints of the same name, and so does this viewer's configuration
        (the one a page connecting later shows); other joints start at 0. Floating and planar
        joints of the same name and type keep their values from the last :meth:`update`. The
        camera stays where the user left it. A shown error (:meth:`show_error`) is cleared, and
        :attr:`warnings` holds the new robot's drawing warnings.

        Args:
            robot: the robot to draw now.
            findings_text: lines to list in the page's findings panel, as ``kinfk check`` prints
                them (``file:line: severity CODE element: message``); empty hides the panel.
        """
        previous, start = self._q, self._start or {}
        self.robot = robot
        self.warnings = []
        self._drawn = False
        types = {j.name: j.type for j in robot.joints}
        floating = {name: T for name, T in self._free[0].items() if types.get(name) == "floating"}
        planar = {name: value for name, value in self._free[1].items() if types.get(name) == "planar"}
        self._free = (floating, planar)
        q = {name: previous.get(name, 0.0) for name in robot.joint_names}
        self._start = {name: start.get(name, 0.0) for name in robot.joint_names}
        self.show_findings(findings_text)
        self.show_error(None)
        self._show(q, robot.fk(q, floating=floating, planar=planar), keep=True)

    def show_findings(self, findings_text: Sequence[str]) -> None:
        """List ``findings_text`` (lines as ``kinfk check`` prints them) in the page's findings panel;
        empty hides it."""
        page.send(self._vis.window, "findings", [str(line) for line in findings_text])

    def show_error(self, message: str | None) -> None:
        """Show ``message`` (why the robot file cannot be loaded now; one or more lines) in a banner
        in the page, or remove the banner (None). The robot drawn last stays on screen.

        Args:
            message: the error as the command line would print it, or None to clear it.
        """
        page.send(self._vis.window, "error", None if message is None else str(message))

    def static_html(self) -> str:
        """A self-contained page of the current scene, sliders included (no server needed, renders from file://)."""
        return page.inject(str(self._vis.static_html()))

    def show(self, *, static: bool = False, height: int = NOTEBOOK_HEIGHT) -> Any:
        """The page, for Jupyter to display inline: an ``<iframe>`` of the live page (it follows
        later :meth:`update` calls; the browser must reach :attr:`url`), or with ``static`` a
        self-contained snapshot of the scene now (sliders work; for a kernel on another machine or
        a notebook saved with its output). Returns an ``IPython.display.HTML``.

        >>> viewer = kinfk.view.Viewer(kinfk.load("robots/gripper.urdf"))
        >>> viewer.update({"wrist": 0.5, "left_finger_joint": 0.02})
        >>> viewer.show()  # as the last line of a cell: the live page inline (so does plain `viewer`)
        <IPython.core.display.HTML object>
        >>> viewer.show(static=True, height=360)  # a snapshot whose sliders work without the kernel
        <IPython.core.display.HTML object>
        """
        from IPython.display import HTML  # only for notebooks

        return HTML(self._iframe(static, height))

    def _repr_html_(self) -> str:
        """Jupyter's inline view of a Viewer: the live page in an iframe (a snapshot when it serves none)."""
        return self._iframe(self._server is None, NOTEBOOK_HEIGHT)

    def _iframe(self, static: bool, height: int) -> str:
        source = f'srcdoc="{html.escape(self.static_html())}"' if static else f'src="{html.escape(self.url)}"'
        return (
            f'<div style="height: {int(height)}px; width: 100%; resize: both; overflow: hidden">'
            f'<iframe {source} title="kinfk view: {html.escape(self.robot.name)}" style="width: 100%; height: 100%; border: none">'
            "</iframe></div>"
        )

    def close(self) -> None:
        """Stop the server; the page stops updating."""
        if self._server is None:
            return
        with contextlib.suppress(Exception):
            self._vis.window.zmq_socket.close(linger=0)  # Visualizer.close() raises in meshcat 0.3.2
        self._server.close()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _key(part: Part) -> object:
    """What a part draws, to tell whether it changed: a mesh geometry by identity (one object per
    file, scale and state on disk), a shape by its parameters, the material by its fields, and
    the placement."""
    geometry = part.geometry
    if isinstance(geometry, MeshGeometry):
        shape: object = geometry.uuid
    else:
        shape = (type(geometry).__name__, repr(sorted((k, repr(v)) for k, v in vars(geometry).items() if k != "uuid")))
    material = repr(sorted((k, repr(v)) for k, v in vars(part.material).items() if k != "uuid"))
    return shape, material, np.asarray(part.T_link_part, dtype=float).tobytes()


def _send(node: meshcat.Visualizer, part: Part) -> None:
    child = node[part.name]
    child.set_object(part.geometry, part.material)
    child.set_transform(part.T_link_part)
