"""The meshcat adapter: poses in, scene out. No kinematics of its own (poses come from Robot.fk).

meshcat's own server binds every interface and is started as a subprocess that outlives its
parent when killed. Here its bridge runs in-process, in a daemon thread with its own event loop,
with the web server bound to ``host`` (loopback by default) and ZeroMQ to loopback: it starts in
milliseconds and dies with the process. It answers only requests whose Host header names it (a
DNS-rebinding page gets 403), and close() frees every socket, fd and thread it made.

>>> viewer = kinfk.Viewer(robot)     # prints nothing; viewer.url is the page to open
>>> viewer.update(q)                 # first call sends geometry, later calls only transforms
"""

from __future__ import annotations

import asyncio
import contextlib
import errno
import io
import ipaddress
import logging
import socket
import threading
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import meshcat
import meshcat.animation
import meshcat.geometry as mg
import meshcat.visualizer
import numpy as np
import tornado.httpserver
import tornado.httputil
import tornado.ioloop
import tornado.web
import zmq
from meshcat.servers import zmqserver

from . import transforms
from .errors import UsageError
from .robot import Robot
from .scene import Part, lambert, link_parts

if TYPE_CHECKING:
    from numpy.typing import ArrayLike


ROOT = "kinfk"  # scene path under which every link sits


LOOPBACK_NAMES = ("127.0.0.1", "localhost", "::1")
WILDCARD_HOSTS = ("", "0.0.0.0", "::")  # bound to every interface
REFUSED_HOST = "403 Forbidden: this viewer answers only to the address it printed (unexpected Host header)\n"


def host_allowed(header: str, host: str, port: int, local_ip: str | None = None) -> bool:
    """Whether a ``Host`` header names this server: ``host`` (the address bound), a loopback name
    or, bound to every interface, ``local_ip`` (where the connection arrived), with ``port`` (80 if
    absent). A DNS-rebinding page (evil.example resolving to 127.0.0.1) reaches the socket, but
    sends ``Host: evil.example:PORT``; tornado's websocket Origin check, comparing Origin with
    Host, lets it through."""
    parsed = _split_host(header)
    if parsed is None or parsed[1] != port:
        return False
    names = {*LOOPBACK_NAMES, host}
    if host in WILDCARD_HOSTS and local_ip:
        names.add(local_ip)
    names.discard("")
    return parsed[0] in {_canonical(name) for name in names}


def _split_host(header: str) -> tuple[str, int] | None:
    """``name:port``, ``[v6]:port`` or either without the port -> (canonical name, port); None if malformed."""
    if header.startswith("["):
        name, bracket, rest = header[1:].partition("]")
        if not bracket or (rest and not rest.startswith(":")):
            return None
        port_text = rest[1:]
    else:
        name, _, port_text = header.partition(":")
        if ":" in port_text:  # an IPv6 address without brackets
            return None
    if not name or (port_text and not (port_text.isascii() and port_text.isdigit())):
        return None
    return _canonical(name), int(port_text) if port_text else 80


def _canonical(name: str) -> str:
    """An IP address in its compressed form (so [0:0::1] is ::1), any other name in lower case."""
    try:
        return ipaddress.ip_address(name).compressed
    except ValueError:
        return name.lower()


class _RefuseHost(tornado.web.RequestHandler):
    """403 and a short text, for every route and method, to a request addressed to another host."""

    def prepare(self) -> None:
        self.set_status(403)
        self.set_header("Content-Type", "text/plain; charset=utf-8")
        self.finish(REFUSED_HOST)


class _QuietWebSocket(zmqserver.WebSocketHandler):
    """meshcat's handler without its prints on every browser connection (tornado's check_origin,
    which refuses a page from another site, is kept)."""

    def open(self) -> None:
        self.bridge.websocket_pool.add(self)
        self.bridge.send_scene(self)

    def on_close(self) -> None:
        self.bridge.websocket_pool.discard(self)


class _LoopbackApplication(tornado.web.Application):
    """A tornado application that listens on ``host`` only (meshcat's binds every interface),
    knows the port it got, and answers only requests whose Host header names it."""

    def __init__(self, handlers: list[Any], host: str) -> None:
        super().__init__(handlers)
        self.host = host
        self.port = 0  # the port bound, once listening
        self.http_server: tornado.httpserver.HTTPServer | None = None

    def listen(self, port: int, address: str | None = None, **kwargs: Any) -> tornado.httpserver.HTTPServer:
        sockets = _bind(self.host, port)
        self.port = int(sockets[0].getsockname()[1])  # for port 0 the ephemeral one
        self.http_server = tornado.httpserver.HTTPServer(self, **kwargs)
        self.http_server.add_sockets(sockets)
        return self.http_server

    def find_handler(self, request: tornado.httputil.HTTPServerRequest, **kwargs: Any) -> Any:
        stream = getattr(request.connection, "stream", None)
        local = getattr(stream, "socket", None)
        local_ip = local.getsockname()[0] if local is not None else None
        if not host_allowed(request.headers.get("Host", ""), self.host, self.port, local_ip):
            return self.get_handler_delegate(request, _RefuseHost)
        return super().find_handler(request, **kwargs)


def _bind(host: str, port: int) -> list[socket.socket]:
    """Listening sockets on every address of ``host``, on one port (for 0 the first one's), as
    tornado.netutil.bind_sockets, which leaves a socket that failed to bind to the garbage collector."""
    sockets: list[socket.socket] = []
    try:
        found = socket.getaddrinfo(host or None, port, socket.AF_UNSPEC, socket.SOCK_STREAM, 0, socket.AI_PASSIVE)
        for family, kind, proto, _, address in dict.fromkeys(found):
            if sockets:
                address = (address[0], sockets[0].getsockname()[1], *address[2:])
            sock = socket.socket(family, kind, proto)
            sockets.append(sock)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            if family == socket.AF_INET6:  # IPv6 only, so that 0.0.0.0 and :: are two sockets
                sock.setsockopt(socket.IPPROTO_IPV6, socket.IPV6_V6ONLY, 1)
            sock.setblocking(False)
            try:
                sock.bind(address)
            except OSError as err:  # as tornado: 'localhost' where IPv6 is half disabled (docker)
                if not (err.errno == errno.EADDRNOTAVAIL and host == "localhost" and family == socket.AF_INET6):
                    raise
                sockets.pop().close()
                continue
            sock.listen(128)
    except BaseException:
        for sock in sockets:
            sock.close()
        raise
    return sockets


class _Bridge(zmqserver.ZMQWebSocketBridge):
    """meshcat's ZMQ <-> websocket bridge, with the web server on ``host`` only and the ZeroMQ
    command socket (unauthenticated scene commands) on 127.0.0.1 whatever the page's host."""

    app: _LoopbackApplication

    def __init__(self, host: str, port: int | None) -> None:
        try:
            super().__init__(zmq_url="tcp://127.0.0.1:*", host=host, port=port)
        except BaseException:
            self.release()
            raise
        # meshcat reports the port asked for (0, not the ephemeral port bound)
        self.fileserver_port = self.app.port
        url_host = f"[{host}]" if ":" in host else host  # an IPv6 address needs brackets in a URL
        self.web_url = f"http://{url_host}:{self.app.port}/static/"

    def make_app(self) -> _LoopbackApplication:
        static = {"path": zmqserver.VIEWER_ROOT, "default_filename": zmqserver.VIEWER_HTML}
        handlers = [(r"/static/(.*)", zmqserver.StaticFileHandlerNoCache, static), (r"/", _QuietWebSocket, {"bridge": self})]
        return _LoopbackApplication(handlers, self.host)

    def setup_zmq(self, url: str) -> Any:
        command_socket, stream, _ = super().setup_zmq(url)  # binds an ephemeral port ('*')
        return command_socket, stream, command_socket.getsockopt(zmq.LAST_ENDPOINT).decode()

    def release(self) -> None:
        """Close the listening sockets and the ZeroMQ socket (on the bridge's thread)."""
        app = getattr(self, "app", None)  # absent, as below, when __init__ failed before it
        if app is not None and app.http_server is not None:
            app.http_server.stop()
        stream = getattr(self, "zmq_stream", None)
        if stream is not None:
            stream.close(linger=0)


class Server:
    """A meshcat bridge in a daemon thread; ``web_url`` is the page, ``zmq_url`` the command socket.

    ``port`` None takes 7000 or the next free one, 0 an ephemeral one; ``web_url`` has the port bound.
    """

    def __init__(self, host: str = "127.0.0.1", port: int | None = None) -> None:
        if port is not None and not 0 <= port <= 65535:
            raise UsageError(f"port {port}: expected 0 to 65535 (0 picks a free port)")
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._bridge: _Bridge | None = None
        self._thread = threading.Thread(target=self._run, args=(host, port), name="kinfk-meshcat", daemon=True)
        self._thread.start()
        self._ready.wait(30)
        if self._error is not None or self._bridge is None:
            self._thread.join(10)
            raise UsageError(f"cannot start the viewer server on {host}:{7000 if port is None else port}: {self._error}")
        self.web_url: str = self._bridge.web_url
        self.zmq_url: str = self._bridge.zmq_url

    def _run(self, host: str, port: int | None) -> None:
        logging.getLogger("tornado.access").setLevel(logging.ERROR)  # no line per request (favicon 404s)
        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        try:
            try:
                self._bridge = _Bridge(host=host, port=port)
            except BaseException as err:  # reported to the starting thread
                self._error = err
                return
            finally:
                self._ready.set()
            self._bridge.ioloop.start()
        finally:
            # else the loop's epoll and self-pipe (3 fds) outlive the thread: tornado maps every
            # IOLoop in a class attribute until it is closed (closing it closes the asyncio loop)
            ioloop = tornado.ioloop.IOLoop.current(instance=False)
            if ioloop is not None:
                ioloop.close()
            loop.close()
            asyncio.set_event_loop(None)

    def close(self) -> None:
        """Stop listening, close every socket and the event loop, and end the thread."""
        bridge = self._bridge
        if bridge is None:
            return
        self._bridge = None

        async def stop() -> None:
            for websocket in list(bridge.websocket_pool):
                stream = websocket.ws_connection.stream if websocket.ws_connection is not None else None
                websocket.close()  # sends the close frame only; a browser that never answers would keep it open
                if stream is not None:
                    stream.close()
            bridge.release()
            # also the kept-alive connections: a browser would otherwise reuse one for a new viewer
            assert bridge.app.http_server is not None
            await bridge.app.http_server.close_all_connections()
            bridge.ioloop.stop()

        bridge.ioloop.add_callback(stop)
        self._thread.join(10)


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
            raise UsageError("Viewer.update takes one configuration; use animate() for a sequence")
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
