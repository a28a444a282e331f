"""The web GUI's server (`refplan ui`): the page and its assets (shipped in
services/ui/static, nothing from elsewhere), the state pushed to every open page by
server-sent events, the camera frames, and the user's requests.

Routes
    GET  /                      the page
    GET  /static/<name>         its script and style sheet (only the files shipped)
    GET  /events                server-sent events: `state` (the model's snapshot, with
                                the cameras' marker outlines) on every change, at once
                                when connecting; a comment every KEEPALIVE_S otherwise
    GET  /camera/<name>.jpg     the camera's latest frame (404 until it sent one)
    POST /api/choose {key, seq, session}; /api/back {seq, session};
         /api/submit {seq, session}; /api/cancel {}
                                answered {ok, notice}; `seq` and `session` name the menu
                                the page showed (see services.ui.live for the refusals)
Bad requests (unknown path, malformed JSON, a missing field) are answered 4xx with a
JSON {ok: false, notice} that names what was wrong; the server never stops for them.
Every open page sees the same state: there is one model and one goals session.
"""

from __future__ import annotations

import json
import threading
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

from services.ui.camera_view import outlines
from services.ui.live import LiveSession
from services.ui.model import LiveModel

STATIC = Path(__file__).with_name("static")
ASSETS = {
    "index.html": "text/html; charset=utf-8",
    "app.js": "text/javascript; charset=utf-8",
    "style.css": "text/css; charset=utf-8",
}
KEEPALIVE_S = 15.0
MAX_BODY = 4096


class Hub:
    """Wakes every event stream when the model changes (a version counter)."""

    def __init__(self) -> None:
        self.changed = threading.Condition()
        self.version = 0
        self.closing = False

    def bump(self, _what: str = "") -> None:
        with self.changed:
            self.version += 1
            self.changed.notify_all()

    def wait(self, seen: int, timeout_s: float) -> int:
        with self.changed:
            self.changed.wait_for(lambda: self.version != seen or self.closing, timeout_s)
            return self.version

    def close(self) -> None:
        with self.changed:
            self.closing = True
            self.changed.notify_all()


def page_state(model: LiveModel) -> dict[str, Any]:
    """The model's snapshot, each camera with its size and the markers it shows."""
    state = model.snapshot()
    with model.lock:
        for name, camera in state["cameras"].items():
            info, seen = model.cameras.get(name), model.detections.get(name)
            camera["width"] = info.width if info else 640
            camera["height"] = info.height if info else 480
            camera["markers"] = outlines(info, seen) if info and seen else []
    return state


class WebServer:
    """The HTTP server on `host:port` (port 0: a free one; `port` says which after)."""

    def __init__(self, model: LiveModel, live: LiveSession, host: str, port: int) -> None:
        self.model = model
        self.live = live
        self.hub = Hub()
        model.listen(self.hub.bump)
        handler = type("Handler", (_Handler,), {"server_of": self})
        self.httpd = ThreadingHTTPServer((host, port), handler)
        self.httpd.daemon_threads = True
        self.port = int(self.httpd.server_address[1])
        self.url = f"http://{host}:{self.port}/"

    def serve_forever(self) -> None:
        self.httpd.serve_forever(poll_interval=0.2)

    def start(self) -> threading.Thread:
        thread = threading.Thread(target=self.serve_forever, name="web", daemon=True)
        thread.start()
        return thread

    def close(self) -> None:
        """Stop serving (from another thread than serve_forever's) and end the streams."""
        self.hub.close()
        self.httpd.shutdown()
        self.httpd.server_close()

    def closed(self) -> None:
        """After serve_forever returned: end the streams, release the port."""
        self.hub.close()
        self.httpd.server_close()


class RequestProblem(Exception):
    def __init__(self, status: HTTPStatus, notice: str) -> None:
        super().__init__(notice)
        self.status = status


class _Handler(BaseHTTPRequestHandler):
    server_of: WebServer
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:
        pass  # a request per click is not worth a line on the terminal

    # --- GET -----------------------------------------------------------------------------
    def do_GET(self) -> None:
        path = self.path.split("?", 1)[0]
        if path == "/":
            self._asset("index.html")
        elif path.startswith("/static/") and path.removeprefix("/static/") in ASSETS:
            self._asset(path.removeprefix("/static/"))
        elif path == "/events":
            self._events()
        elif path.startswith("/camera/") and path.endswith(".jpg"):
            self._frame(path.removeprefix("/camera/").removesuffix(".jpg"))
        else:
            self._json(HTTPStatus.NOT_FOUND, {"ok": False, "notice": f"no page {path!r}"})

    def _asset(self, name: str) -> None:
        body = (STATIC / name).read_bytes()
        self._send(HTTPStatus.OK, ASSETS[name], body)

    def _frame(self, camera: str) -> None:
        frame = self.server_of.model.frames.get(camera)
        if frame is None:
            self._json(HTTPStatus.NOT_FOUND, {"ok": False, "notice": f"no frame of {camera!r}"})
            return
        kind = "image/png" if frame.format == "png" else "image/jpeg"
        self._send(HTTPStatus.OK, kind, frame.data)

    def _events(self) -> None:
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", "text/event-stream")
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "close")
        self.end_headers()
        self.close_connection = True
        hub, seen = self.server_of.hub, -1
        try:
            while not hub.closing:
                version = hub.wait(seen, KEEPALIVE_S)
                if version == seen:
                    self.wfile.write(b": keepalive\n\n")
                else:
                    seen = version
                    data = json.dumps(page_state(self.server_of.model))
                    self.wfile.write(f"event: state\ndata: {data}\n\n".encode())
                self.wfile.flush()
        except (BrokenPipeError, ConnectionResetError):
            return  # the page went away

    # --- POST ----------------------------------------------------------------------------
    def do_POST(self) -> None:
        try:
            body = self._body()
            live = self.server_of.live
            match self.path:
                case "/api/choose":
                    ok = live.choose(_field(body, "key", str), self._menu(body))
                case "/api/back":
                    ok = live.back(self._menu(body))
                case "/api/submit":
                    ok = bool(live.submit(self._menu(body)))
                case "/api/cancel":
                    ok = live.cancel()
                case _:
                    raise RequestProblem(HTTPStatus.NOT_FOUND, f"no action {self.path!r}")
        except RequestProblem as problem:
            self._json(problem.status, {"ok": False, "notice": str(problem)})
            return
        notices = self.server_of.model.notices
        latest = notices[-1].text if notices and not ok else ""
        self._json(HTTPStatus.OK, {"ok": ok, "notice": latest})

    def _body(self) -> dict[str, Any]:
        try:
            length = int(self.headers.get("Content-Length", "0"))
        except ValueError:
            raise RequestProblem(HTTPStatus.BAD_REQUEST, "Content-Length is not a number") from None
        if not 0 <= length <= MAX_BODY:
            raise RequestProblem(HTTPStatus.BAD_REQUEST, f"a body of {length} bytes is refused")
        raw = self.rfile.read(length) if length else b"{}"
        try:
            body = json.loads(raw)
        except (ValueError, UnicodeDecodeError):
            raise RequestProblem(
                HTTPStatus.BAD_REQUEST, f"the body of {self.path} is not JSON: {raw[:60]!r}"
            ) from None
        if not isinstance(body, dict):
            raise RequestProblem(
                HTTPStatus.BAD_REQUEST, f"the body of {self.path} is not an object"
            )
        return body

    def _menu(self, body: dict[str, Any]) -> int:
        """The menu the page showed; a page of another session is told so (stale)."""
        seq: int = _field(body, "seq", int)
        session: str = _field(body, "session", str)
        view = self.server_of.model.menu
        if view is not None and session != view.session_id:
            if submitted := self.server_of.live.submitted_from(session):
                raise RequestProblem(
                    HTTPStatus.CONFLICT,
                    f"that goal was already submitted as {submitted}: not submitted again",
                )
            notice = (
                f"this page showed session {session}, which has ended (the goals service or "
                f"refplan ui restarted): nothing was done; the menu of session "
                f"{view.session_id} is shown now"
            )
            raise RequestProblem(HTTPStatus.CONFLICT, notice)
        return seq

    # --- replies -------------------------------------------------------------------------
    def _json(self, status: HTTPStatus, data: dict[str, Any]) -> None:
        self._send(status, "application/json", json.dumps(data).encode())

    def _send(self, status: HTTPStatus, kind: str, body: bytes) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)


def _field(body: dict[str, Any], name: str, kind: type) -> Any:
    value = body.get(name)
    if not isinstance(value, kind) or isinstance(value, bool):
        raise RequestProblem(
            HTTPStatus.BAD_REQUEST, f"field {name!r} must be a {kind.__name__}, got {value!r}"
        )
    return value
