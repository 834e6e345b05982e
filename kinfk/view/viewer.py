"""The meshcat adapter: poses in, scene out. No kinematics of its own (poses come from Robot.fk).

meshcat's own server binds every interface and is started as a subprocess that outlives its
parent when killed. Here its bridge runs in-process (:mod:`kinfk.view.server`): it starts in
milliseconds, answers only to the address it printed, and dies with the process.

>>> viewer = kinfk.view.Viewer(robot)  # prints nothing; viewer.url is the page to open
>>> viewer.update(q)                    # first call sends geometry, later calls only transforms
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Mapping
from typing import TYPE_CHECKING

import meshcat
import meshcat.animation
import meshcat.geometry as mg
import meshcat.visualizer
import numpy as np

from .. import transforms
from ..errors import ConfigurationError
from ..robot import Robot
from .scene import Part, lambert, link_parts
from .server import Server

if TYPE_CHECKING:
    from numpy.typing import ArrayLike


ROOT = "kinfk"  # scene path under which every link sits


class _Window(meshcat.visualizer.ViewerWindow):
    """meshcat's client side, closing the ZeroMQ socket it replaces (its __init__ connects twice
    and leaves the first socket to the garbage collector)."""

    def connect_zmq(self) -> None:
        previous = getattr(self, "zmq_socket", None)
        super().connect_zmq()
        if previous is not None:
            previous.close(linger=0)


class Viewer:
    """A robot drawn in meshcat. ``update(q)`` poses it; ``url`` is where to look.

    Args:
        robot: the robot to draw.
        host, port: where the web page is served (loopback by default; ``port`` None picks 7000 or
            the next free one).
        collision: draw collision geometry instead of visuals.
        frames: draw an axis triad at every link frame and each joint's axis as an arrow.
        packages: ``package://`` name -> folder, as for ``kinfk check --package``.
    """

    def __init__(
        self,
        robot: Robot,
        *,
        host: str = "127.0.0.1",
        port: int | None = None,
        collision: bool = False,
        frames: bool = False,
        packages: Mapping[str, str] | None = None,
    ) -> None:
        self.robot = robot
        self.warnings: list[str] = []
        self._server = Server(host, port)
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL itself
                window = _Window(self._server.zmq_url, start_server=False, server_args=[])
        except BaseException:
            self._server.close()
            raise
        self._vis = meshcat.Visualizer(window=window)
        self._options = (collision, frames, dict(packages or {}))
        self._drawn = False

    @property
    def url(self) -> str:
        """The page showing the robot (on loopback unless another host was asked for)."""
        return self._server.web_url

    def draw(self) -> None:
        """Send every link's geometry once (done by the first :meth:`update`)."""
        if self._drawn:
            return
        collision, frames, packages = self._options
        self._vis[ROOT].delete()
        for link in self.robot.model.links:
            node = self._vis[ROOT][link.name]
            for part in link_parts(self.robot.model, link, collision, packages, self.warnings):
                _send(node, part)
            if frames:
                node["frame"].set_object(mg.triad(0.1))
        if frames:
            for joint in self.robot.joints:
                if joint.dof == 1 or joint.type == "planar":
                    _send(self._vis[ROOT][joint.child], _axis_arrow(joint.axis))
        self._drawn = True

    def update(
        self,
        q: ArrayLike | Mapping[str, ArrayLike],
        *,
        floating: Mapping[str, ArrayLike] | None = None,
        planar: Mapping[str, ArrayLike] | None = None,
    ) -> None:
        """Pose the robot at ``q`` (as for :meth:`Robot.fk`, one configuration)."""
        poses = self.robot.fk(q, floating=floating, planar=planar)
        if next(iter(poses.values())).ndim != 2:
            raise ConfigurationError("Viewer.update takes one configuration; use animate() for a sequence")
        first = not self._drawn
        self.draw()
        for link, T in poses.items():
            self._vis[ROOT][link].set_transform(T)
        if first:
            self.frame(np.array([T[:3, 3] for T in poses.values()]))

    def frame(self, points: np.ndarray) -> None:
        """Aim meshcat's camera at the middle of ``points`` (n, 3), from far enough to see them all
        (meshcat's default view shows a metre-sized robot as a few pixels)."""
        low, high = points.min(axis=0), points.max(axis=0)
        size = max(float(np.max(high - low)), 0.3)
        # meshcat's camera orbits the origin; under "rotated" its position is in three.js axes
        # (y up): in front, to the side and above, as far as the robot is large
        self._vis["/Cameras/default/rotated/<object>"].set_property(
            "position", [1.5 * size, 0.8 * size + float(high[2]) / 2, 1.5 * size]
        )

    def animate(
        self,
        qs: ArrayLike,
        fps: float = 30.0,
        *,
        floating: Mapping[str, ArrayLike] | None = None,
        planar: Mapping[str, ArrayLike] | None = None,
    ) -> None:
        """Send the sequence ``qs`` (N, dof) as one meshcat animation the user scrubs in the page."""
        poses = self.robot.fk(np.atleast_2d(np.asarray(qs, dtype=float)), floating=floating, planar=planar)
        self.draw()
        frames = next(iter(poses.values())).shape[0]
        animation = meshcat.animation.Animation(default_framerate=fps)
        for i in range(frames):
            with animation.at_frame(self._vis, i) as frame:
                for link, Ts in poses.items():
                    frame[ROOT][link].set_transform(Ts[i])
        for link, Ts in poses.items():  # the static scene shows the first frame
            self._vis[ROOT][link].set_transform(Ts[0])
        self.frame(np.concatenate([Ts[:, :3, 3] for Ts in poses.values()]))
        self._vis.set_animation(animation, play=True, repetitions=1)  # meshcat's slider moves only started actions

    def static_html(self) -> str:
        """A self-contained page of the current scene (no server needed, renders from file://)."""
        return str(self._vis.static_html())

    def close(self) -> None:
        """Stop the server; the page stops updating."""
        with contextlib.suppress(Exception):
            self._vis.window.zmq_socket.close(linger=0)  # Visualizer.close() raises in meshcat 0.3.2
        self._server.close()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _send(node: meshcat.Visualizer, part: Part) -> None:
    child = node[part.name]
    child.set_object(part.geometry, part.material)
    child.set_transform(part.T_link_part)


def _axis_arrow(axis: np.ndarray, length: float = 0.15) -> Part:
    """A thin cylinder along the unit ``axis`` from the joint origin (the child frame at zero)."""
    y = np.array([0.0, 1.0, 0.0])
    v = np.cross(y, axis)
    s, c = np.linalg.norm(v), float(y @ axis)
    R = np.eye(3) if s < 1e-12 else transforms.rot_axis(v / s, np.arctan2(s, c))
    if s < 1e-12 and c < 0:
        R = transforms.rot_x(np.pi)
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = R @ np.array([0.0, length / 2, 0.0])
    return Part("axis", mg.Cylinder(length, 0.004), lambert((0.9, 0.8, 0.1, 1.0)), T)
