"""The viewer's web server: meshcat's ZeroMQ-websocket bridge run in-process, on a daemon thread
with its own event loop, bound to ``host`` (loopback by default), ZeroMQ on loopback.

It answers only requests whose Host header names the address it is bound to (a DNS-rebinding
page gets 403), binds its own sockets (closing them when a port is taken), and ``close()`` frees
every socket, fd and thread it made. It serves meshcat's page with kinfk's joint panel in it
(:mod:`kinfk.view.page`). No robot and no kinematics here: :mod:`kinfk.view.viewer` sends the scene
through it, and answers the page's requests (a drag's IK: :mod:`kinfk.view.drag`) through
:meth:`Server.answer`: a request is ``{"kinfk": KIND, "request": {...}}`` in JSON on the page's
websocket, handled on one worker thread (in order, the event loop never waiting), the answer sent
to that page only as the page message ``KIND``.
"""

from __future__ import annotations

import asyncio
import errno
import ipaddress
import json
import logging
import socket
import threading
import traceback
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from types import TracebackType
from typing import Any

import tornado.httpserver
import tornado.httputil
import tornado.ioloop
import tornado.log
import tornado.web
import umsgpack
import zmq
from meshcat.servers import zmqserver

from ..errors import ArgumentError, printable
from ..numbers import whole
from . import page

LOOPBACK_NAMES = ("127.0.0.1", "localhost", "::1")
WILDCARD_HOSTS = ("", "0.0.0.0", "::")  # bound to every interface
REFUSED_HOST = "403 Forbidden: this viewer answers only to the address it printed (unexpected Host header)\n"
MAX_REQUEST_BYTES = 1 << 16  # a page's request (an IK target and a seed) is a few hundred bytes
Answer = Callable[[Any], Any]  # a request's "request" value -> the answer, plain msgpack values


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
    port = whole(port_text) if port_text else 80  # int() of 4,301 digits raised ValueError: a 500 and a traceback
    if not name or port is None:
        return None
    return _canonical(name), port


def _canonical(name: str) -> str:
    """An IP address in its compressed form (so [0:0::1] is ::1), any other name in lower case."""
    try:
        return ipaddress.ip_address(name).compressed
    except ValueError:
        return name.lower()


def _log(logger: logging.Logger, level: int, *lines: str) -> None:
    """One record of ``lines`` on ``logger``, each through :func:`printable` (a newline in one is
    shown as ``\\n``): a request's path and headers are any web page's choice, and the log is the
    terminal running ``kinfk view``."""
    logger.log(level, "%s", "\n".join(printable(line) for line in lines))


def _summary(request: tornado.httputil.HTTPServerRequest) -> str:
    return f"{request.method} {request.uri} ({request.remote_ip})"  # as tornado's own log lines say it


class _EscapedLog(tornado.web.RequestHandler):
    """A handler whose log lines (tornado's: the status, the request, the reason, which for a
    refused static file is the decoded path) are escaped."""

    def log_exception(self, typ: type[BaseException] | None, value: BaseException | None, tb: TracebackType | None) -> None:
        if isinstance(value, tornado.web.HTTPError):
            if value.log_message:  # only a reason is worth a line, as in tornado
                reason = value.log_message % value.args if value.args else value.log_message
                _log(tornado.log.gen_log, logging.WARNING, f"{value.status_code} {_summary(self.request)}: {reason}")
        else:
            trace = "".join(traceback.format_exception(typ, value, tb)).splitlines() if value is not None else []
            _log(tornado.log.app_log, logging.ERROR, f"Uncaught exception {_summary(self.request)}", *trace)


class _RefuseHost(_EscapedLog):
    """403 and a short text, for every route and method, to a request addressed to another host."""

    def prepare(self) -> None:
        self.set_status(403)
        self.set_header("Content-Type", "text/plain; charset=utf-8")
        self.finish(REFUSED_HOST)


class _Page(_EscapedLog):
    """meshcat's index.html with kinfk's joint panel (:func:`kinfk.view.page.index_html`), never cached."""

    def get(self) -> None:
        self.set_header("Content-Type", "text/html; charset=utf-8")
        self.set_header("Cache-Control", "no-store, no-cache, must-revalidate, max-age=0")
        self.finish(page.index_html())


class _QuietWebSocket(_EscapedLog, zmqserver.WebSocketHandler):
    """meshcat's handler without its prints on every browser connection (tornado's check_origin,
    which refuses a page from another site, is kept)."""

    def open(self) -> None:
        self.bridge.websocket_pool.add(self)
        self.bridge.send_scene(self)

    def on_close(self) -> None:
        self.bridge.websocket_pool.discard(self)

    def on_message(self, message: str | bytes) -> None:
        """A page's request for Python (:meth:`Server.answer`), or meshcat's image the page captured;
        anything else is logged and dropped (meshcat's handler raised on it, closing the websocket)."""
        image, kind, request = _request(message)
        if image:
            super().on_message(message)
            return
        if kind is None:
            _log(tornado.log.app_log, logging.WARNING, "the page sent a message that is no request (dropped)")
            return
        answer = self.bridge.answers.get(kind)
        if answer is None:
            _log(tornado.log.app_log, logging.WARNING, f"the page asked for {kind!r}, which this viewer does not answer")
            return
        future = self.bridge.worker.submit(answer, request)
        future.add_done_callback(lambda done: self._later(kind, done))

    def _later(self, kind: str, done: Future[Any]) -> None:
        """On the worker thread: hand the answer to the event loop (gone when the server closed)."""
        try:
            self.bridge.ioloop.add_callback(self._reply, kind, done)
        except RuntimeError:  # the loop is closed
            pass

    def _reply(self, kind: str, done: Future[Any]) -> None:
        if done.cancelled() or self.ws_connection is None:
            return
        error = done.exception()
        if error is not None:  # an answer raises only on a bug: the page hears nothing, the log has it
            trace = traceback.format_exception(type(error), error, error.__traceback__)
            _log(tornado.log.app_log, logging.ERROR, f"answering the page's {kind!r}", *"".join(trace).splitlines())
            return
        message = {"type": "set_property", "path": f"/{page.PAGE_ROOT}/{kind}", "property": "value", "value": done.result()}
        self.write_message(umsgpack.packb(message), binary=True)


def _request(message: str | bytes) -> tuple[bool, str | None, Any]:
    """``(False, KIND, request)`` of a page's ``{"kinfk": KIND, "request": ...}``, ``(True, None,
    None)`` for meshcat's captured image ``{"type": "img", "data": ...}``, ``(False, None, None)``
    for anything else."""
    if isinstance(message, bytes):
        return False, None, None
    try:
        data = json.loads(message)
    except ValueError:
        return False, None, None
    if not isinstance(data, dict):
        return False, None, None
    if data.get("type") == "img" and isinstance(data.get("data"), str):
        return True, None, None
    if not isinstance(data.get("kinfk"), str) or len(message) > MAX_REQUEST_BYTES:
        return False, None, None
    return False, data["kinfk"], data.get("request")


class _StaticFiles(_EscapedLog, zmqserver.StaticFileHandlerNoCache):
    """meshcat's viewer files, with escaped log lines (a path outside them is refused with a 403 and
    its decoded name)."""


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

    def log_request(self, handler: tornado.web.RequestHandler) -> None:
        """The access log line, as tornado's (INFO below 400, WARNING below 500, else ERROR), escaped."""
        status = handler.get_status()
        level = logging.INFO if status < 400 else logging.WARNING if status < 500 else logging.ERROR
        if tornado.log.access_log.isEnabledFor(level):
            took_ms = 1000.0 * handler.request.request_time()
            _log(tornado.log.access_log, level, f"{status} {_summary(handler.request)} {took_ms:.2f}ms")


def _bind(host: str, port: int) -> list[socket.socket]:
    """Listening sockets on every address of ``host``, on one port (for 0 the first one's), as
    tornado.netutil.bind_sockets, which leaves a socket that failed to bind to the garbage collector."""
    sockets: list[socket.socket] = []
    try:
        found = socket.getaddrinfo(host or None, port, socket.AF_UNSPEC, socket.SOCK_STREAM, 0, socket.AI_PASSIVE)
        for family, kind, proto, _, found_address in dict.fromkeys(found):
            # for port 0, every address takes the port the first one was given
            address: tuple[object, ...] = tuple(found_address)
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

    def __init__(self, host: str, port: int | None, answers: dict[str, Answer], worker: ThreadPoolExecutor) -> None:
        self.answers = answers  # the page's requests Python answers, by kind
        self.worker = worker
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
        handlers = [
            (r"/static/(?:index\.html)?", _Page),
            (r"/static/(.*)", _StaticFiles, static),
            (r"/", _QuietWebSocket, {"bridge": self}),
        ]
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
            raise ArgumentError(f"port {port}: expected 0 to 65535 (0 picks a free port)")
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._bridge: _Bridge | None = None
        self._answers: dict[str, Answer] = {}
        self._worker = ThreadPoolExecutor(
            max_workers=1, thread_name_prefix="kinfk-answer"
        )  # its thread starts on the first request
        self._thread = threading.Thread(target=self._run, args=(host, port), name="kinfk-meshcat", daemon=True)
        self._thread.start()
        self._ready.wait(30)
        if self._error is not None or self._bridge is None:
            self._thread.join(10)
            raise ArgumentError(f"cannot start the viewer server on {host}:{7000 if port is None else port}: {self._error}")
        self.web_url: str = self._bridge.web_url
        self.zmq_url: str = self._bridge.zmq_url

    def _run(self, host: str, port: int | None) -> None:
        logging.getLogger("tornado.access").setLevel(logging.ERROR)  # no line per request (favicon 404s)
        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        try:
            try:
                self._bridge = _Bridge(host=host, port=port, answers=self._answers, worker=self._worker)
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

    def answer(self, kind: str, answer: Answer) -> None:
        """Answer the page's requests of ``kind`` with ``answer(request)``, called on the server's
        worker thread (one request at a time, in the order they came); its value (msgpack-able)
        goes back to the page that asked as the page message ``kind``. An exception is logged and
        the page gets no answer: ``answer`` should turn bad requests into answers that say so."""
        self._answers[kind] = answer

    def close(self) -> None:
        """Stop listening, close every socket and the event loop, and end the threads."""
        bridge = self._bridge
        if bridge is None:
            self._worker.shutdown(wait=True, cancel_futures=True)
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
        self._worker.shutdown(wait=True, cancel_futures=True)  # a request being answered finishes first
