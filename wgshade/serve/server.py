"""`wgshade serve`: the explorer as a local web page, on the standard library's HTTP server.

The page (wgshade/serve/web/, shipped in the wheel; no build step) sends the settings it shows
under its own session name, and the server renders them with that page's Explorer (its own
scene and settings; every page's share one Renderer) and answers with each pane's RGBA rows
(frame_body). A page keeps one request in flight and sends only its newest settings when the
answer comes, and the server drops a request that a newer one from the same page has
overtaken while it waited for the renderer: settings that change faster than frames are
drawn are coalesced, never queued.

Only the file the server was started with and the files uploaded through the page are read;
a request whose Host is not the address served, or a POST from a page of another site, is
refused; every setting is checked (wgshade.serve.explorer), request bodies are limited in
size, and a bad request is answered with a one-line error and changes nothing.
"""

from __future__ import annotations

import ipaddress
import json
import os
import re
import shutil
import socket
import tempfile
import threading
import zlib
from collections import OrderedDict
from dataclasses import dataclass
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any
from urllib.parse import parse_qs, urlparse

import numpy as np

from wgshade.scene.errors import InputError

WEB_FOLDER = Path(__file__).with_name("web")   # the page: package data in the wheel
MAX_SETTINGS_BYTES = 64 * 1024
MAX_UPLOAD_BYTES = 64 * 1024 * 1024
UPLOAD_EXTENSIONS = (".ray", ".obj", ".ply", ".stl", ".off", ".glb", ".gltf")
MAX_SESSIONS = 64            # pages whose settings are kept (a class), the least recent dropped
MAX_UPLOADED_SESSIONS = 8    # of them, pages with a scene of their own uploaded
SESSION_NAME = re.compile(r"[A-Za-z0-9_-]{0,64}")
PAGES = {"/": ("index.html", "text/html; charset=utf-8"),
         "/explorer.js": ("explorer.js", "text/javascript; charset=utf-8"),
         "/explorer.css": ("explorer.css", "text/css; charset=utf-8")}
# The page's icon, a shaded sphere (here, not a file: the wheel ships web/'s html, js, css)
FAVICON = (b'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 32 32"><defs><radialGradient '
           b'id="s" cx="0.35" cy="0.3" r="0.75"><stop offset="0" stop-color="#fff6c8"/><stop '
           b'offset="0.35" stop-color="#c89b3c"/><stop offset="1" stop-color="#2b1d05"/>'
           b'</radialGradient></defs><circle cx="16" cy="16" r="15" fill="url(#s)"/></svg>')


def address_family(host: str, port: int) -> socket.AddressFamily:
    """The family of the address `host` names (IPv6 for ::1 or ::); OSError if none."""
    found = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    return found[0][0]


def host_and_port(host: str, port: int) -> str:
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"


def canonical_host(name: str) -> str:
    """A host name lower-cased, an IP address in its one written form."""
    try:
        return str(ipaddress.ip_address(name))
    except ValueError:
        return name.lower().rstrip(".")


def split_host(header: str) -> tuple[str, int | None]:
    """A Host header's name (an IPv6 address without its brackets) and port: 80 where it
    gives none, None where it is not a number."""
    header = header.strip()
    if header.startswith("["):
        name, _, rest = header[1:].partition("]")
    else:
        name, colon, port = header.partition(":")
        rest = colon + port
    if not rest:
        return name, 80
    return name, int(rest[1:]) if rest[0] == ":" and rest[1:].isdigit() else None


FRAME_TYPE = "application/x-wgshade-frame"


def frame_body(header: dict[str, Any], images: list[np.ndarray]) -> bytes:
    """A render's answer: the JSON header's length (4 bytes, little-endian), the header (the
    settings and each pane's mode, width and height), then each pane's RGBA rows, top first:
    a page puts them on its canvas as they are, nothing to decode."""
    text = json.dumps(header).encode()
    return b"".join([len(text).to_bytes(4, "little"), text,
                     *(np.ascontiguousarray(image, np.uint8).tobytes() for image in images)])


def gzipped(body: bytes) -> bytes:
    """gzip at zlib's fastest level: a 512x512 picture in about 2.5 ms to a tenth of its
    size (a PNG took 6.5 ms), which the browser's network stack undoes."""
    packer = zlib.compressobj(1, zlib.DEFLATED, 16 + zlib.MAX_WBITS)
    return packer.compress(body) + packer.flush()


class HostNames:
    """The names a request's Host may give for the address served: the address, the name it
    was given as, localhost where a loopback or every address is served, and this machine's
    names and any of its addresses where every address is. A page of another site whose
    name resolves to this machine (DNS rebinding) sends its own name, and is refused."""

    def __init__(self, given: str, bound: str, port: int) -> None:
        self.port = port
        served = ipaddress.ip_address(bound)
        self.any_address = served.is_unspecified
        self.names = {canonical_host(given), canonical_host(bound)}
        if served.is_loopback or served.is_unspecified:
            self.names.add("localhost")
        if not served.is_loopback:
            self.names |= {canonical_host(socket.gethostname()),
                           canonical_host(socket.getfqdn())}

    def allows(self, header: str | None) -> bool:
        name, port = split_host(header or "")
        if port != self.port:
            return False
        name = canonical_host(name)
        return name in self.names or (self.any_address and _is_address(name))


def _is_address(name: str) -> bool:
    try:
        ipaddress.ip_address(name)
        return True
    except ValueError:
        return False


@dataclass
class Session:
    explorer: Any
    folder: str | None = None   # its uploaded file's, removed when the session goes


class Sessions:
    """Each page's own Explorer, by the session name the page sends: a page's scene and
    settings are its own, every one made from the scene the server was started with and
    sharing its Renderer (one device) and lock. The least recently used are dropped."""

    def __init__(self, template: Any, limit: int = MAX_SESSIONS,
                 uploaded_limit: int = MAX_UPLOADED_SESSIONS) -> None:
        self.template, self.limit, self.uploaded_limit = template, limit, uploaded_limit
        self._kept: OrderedDict[str, Session] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, name: str) -> Any:
        """The session's Explorer, or a fresh one for a new session, which is kept only
        once `keep` is called (a refused request leaves no session behind)."""
        with self._lock:
            session = self._kept.get(name)
            if session is not None:
                self._kept.move_to_end(name)
                return session.explorer
        return self.template.fresh()

    def keep(self, name: str, explorer: Any, folder: str | None = None) -> None:
        """Keep the session's Explorer (with its upload's folder, if it has a new one)."""
        with self._lock:
            old = self._kept.pop(name, None)
            if old is not None and folder is None:
                folder = old.folder if old.explorer is explorer else None
            if old is not None and old.folder not in (None, folder):
                shutil.rmtree(old.folder, ignore_errors=True)
            self._kept[name] = Session(explorer, folder)
            uploaded = [key for key, kept in self._kept.items() if kept.folder is not None]
            dropped = uploaded[:max(len(uploaded) - self.uploaded_limit, 0)]
            dropped += [key for key in self._kept if key not in dropped][
                :max(len(self._kept) - len(dropped) - self.limit, 0)]
            for key in dropped:
                gone = self._kept.pop(key)
                if gone.folder is not None:
                    shutil.rmtree(gone.folder, ignore_errors=True)

    def __len__(self) -> int:
        return len(self._kept)


class ExplorerServer(ThreadingHTTPServer):
    daemon_threads = True

    def __init__(self, address: tuple[str, int], explorer: Any) -> None:
        self.explorer = explorer   # the scene as started: each new page's is made from it
        self.sessions = Sessions(explorer)
        self.newest: dict[str, int] = {}     # each page's newest request number
        self.newest_lock = threading.Lock()
        # before binding: a bind that fails calls server_close, which removes it
        self.uploads = tempfile.TemporaryDirectory(prefix="wgshade-uploads-")
        self.address_family = address_family(*address)
        super().__init__(address, ExplorerHandler)
        self.host_names = HostNames(address[0], *self.server_address[:2])

    def server_close(self) -> None:
        super().server_close()
        self.uploads.cleanup()

    def overtaken(self, client: str, number: int, arriving: bool) -> bool:
        """Whether a newer request of this page has come (noting this one when arriving)."""
        with self.newest_lock:
            if arriving:
                self.newest[client] = max(self.newest.get(client, -1), number)
                if len(self.newest) > 1000:   # pages that left
                    self.newest = {client: self.newest[client]}
            return number < self.newest.get(client, -1)


class ExplorerHandler(BaseHTTPRequestHandler):
    server: ExplorerServer
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:   # quiet: a page polls a lot
        pass

    # ----- answers

    def _send(self, status: int, body: bytes, kind: str,
              headers: dict[str, str] | None = None) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        for name, value in (headers or {}).items():
            self.send_header(name, value)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, document: Any, status: int = HTTPStatus.OK) -> None:
        self._send(status, json.dumps(document).encode(), "application/json")

    def _error(self, message: str, status: int = HTTPStatus.BAD_REQUEST) -> None:
        self._json({"error": message.splitlines()[0] if message else "bad request"}, status)

    def _body(self, limit: int) -> bytes:
        length = self.headers.get("Content-Length")
        if length is None or not length.isdigit():
            raise InputError("a request body needs its Content-Length")
        if int(length) > limit:
            self.close_connection = True
            raise InputError(f"request body over {limit} bytes")
        return self.rfile.read(int(length))

    def _refused_host(self) -> bool:
        """Whether the request's Host is not the address served (answered 403 if so)."""
        if self.server.host_names.allows(self.headers.get("Host")):
            return False
        self._error(f"this server does not serve the host {self.headers.get('Host')!r}",
                    HTTPStatus.FORBIDDEN)
        return True

    def _refused_origin(self) -> bool:
        """Whether a state-changing request comes from a page of another site (403 if so):
        a browser names the page's origin in every POST, and fetch metadata where it can."""
        origin, site = self.headers.get("Origin"), self.headers.get("Sec-Fetch-Site")
        foreign = site is not None and site not in ("same-origin", "none")
        if origin is not None:
            parts = urlparse(origin)
            foreign |= parts.scheme != "http" or parts.netloc.lower() != \
                self.headers.get("Host", "").strip().lower() or bool(parts.path)
        if not foreign:
            return False
        self._error(f"requests from another site ({origin or site}) are refused",
                    HTTPStatus.FORBIDDEN)
        return True

    def _session(self) -> str:
        """The page's session name (?session=, letters, digits, - and _; none: a session
        of its own for scripts)."""
        name = (parse_qs(urlparse(self.path).query).get("session") or [""])[0]
        if not SESSION_NAME.fullmatch(name):
            raise InputError("session must be up to 64 letters, digits, - or _")
        return name

    def _settings(self) -> dict[str, Any]:
        body = self._body(MAX_SETTINGS_BYTES)
        try:
            document = json.loads(body)
        except (ValueError, UnicodeDecodeError):
            raise InputError("the body is not JSON") from None
        if not isinstance(document, dict):
            raise InputError("the body must be a JSON object")
        return document

    # ----- routes

    def do_GET(self) -> None:
        if self._refused_host():
            return
        path = urlparse(self.path).path
        try:
            if path in PAGES:
                name, kind = PAGES[path]
                body = (WEB_FOLDER / name).read_bytes()
                self._send(HTTPStatus.OK, body, kind)
            elif path in ("/favicon.svg", "/favicon.ico"):
                self._send(HTTPStatus.OK, FAVICON, "image/svg+xml")
            elif path == "/api/state":
                self._json(self.server.sessions.get(self._session()).description())
            elif path == "/api/scene.ray":
                explorer = self.server.sessions.get(self._session())
                stem = os.path.splitext(explorer.name)[0]
                self._send(HTTPStatus.OK, explorer.scene_file().encode(), "text/plain; "
                           "charset=utf-8", {"Content-Disposition":
                                             f'attachment; filename="{stem}-explored.ray"'})
            else:
                self._error(f"no such page {path}", HTTPStatus.NOT_FOUND)
        except InputError as error:
            self._error(str(error))

    do_HEAD = do_GET

    def do_POST(self) -> None:
        if self._refused_host() or self._refused_origin():
            self.close_connection = True   # its body, unread, is not taken for a request
            return
        path = urlparse(self.path).path
        try:
            if path == "/api/render":
                self._render()
            elif path == "/api/pick":
                document = self._settings()
                x, y = document.get("x"), document.get("y")
                if not all(isinstance(v, int) and not isinstance(v, bool) for v in (x, y)):
                    raise InputError("pick needs whole numbers x and y")
                self._json({"object": self.server.sessions.get(self._session()).pick(x, y)})
            elif path == "/api/upload":
                self._upload()
            else:
                self._error(f"no such action {path}", HTTPStatus.NOT_FOUND)
        except InputError as error:
            self._error(str(error))
        except Exception as error:   # the server goes on serving; the page says what failed
            self._error(f"internal error: {type(error).__name__}: {error}",
                        HTTPStatus.INTERNAL_SERVER_ERROR)

    def _render(self) -> None:
        session = self._session()
        document = self._settings()
        number = document.get("seq", 0)
        if not isinstance(number, int) or isinstance(number, bool):
            raise InputError("seq must be a whole number")
        explorer = self.server.sessions.get(session)
        self.server.overtaken(session, number, arriving=True)
        # Its settings and its picture in one hold of the lock: the picture is of the state
        # its own settings made, not of another request's that came in between; while
        # waiting for the renderer a newer request may come, and this one's picture is skipped.
        with explorer.lock:
            explorer.update(document.get("settings", {}))
            self.server.sessions.keep(session, explorer)
            if self.server.overtaken(session, number, arriving=False):
                self._json({"seq": number, "stale": True})
                return
            panes = explorer.render()
            description = explorer.description()
        header = {"seq": number, **description,
                  "panes": [{"mode": mode, "width": image.shape[1], "height": image.shape[0]}
                            for mode, image in panes]}
        body = frame_body(header, [image for _, image in panes])
        if "gzip" in self.headers.get("Accept-Encoding", ""):
            self._send(HTTPStatus.OK, gzipped(body), FRAME_TYPE, {"Content-Encoding": "gzip"})
        else:
            self._send(HTTPStatus.OK, body, FRAME_TYPE)

    def _upload(self) -> None:
        session = self._session()
        query = parse_qs(urlparse(self.path).query)
        name = os.path.basename((query.get("name") or [""])[0])
        extension = os.path.splitext(name)[1].lower()
        if extension not in UPLOAD_EXTENSIONS:
            raise InputError(f"upload a scene or mesh file ({', '.join(UPLOAD_EXTENSIONS)}), "
                             f"not {name or 'a file with no name'!r}")
        body = self._body(MAX_UPLOAD_BYTES)
        from wgshade.serve.explorer import Explorer

        folder = tempfile.mkdtemp(dir=self.server.uploads.name)
        try:
            path = os.path.join(folder, name)
            with open(path, "wb") as stream:
                stream.write(body)
            template = self.server.explorer
            explorer = Explorer(path, template.renderer, lock=template.lock, confine=folder)
            if not explorer.base.objects:   # (a file of comments: nothing to explore)
                raise InputError(f"{name}: the scene has no objects")
        except BaseException:   # a broken file: the session keeps its scene
            shutil.rmtree(folder, ignore_errors=True)
            raise
        self.server.sessions.keep(session, explorer, folder)
        self._json(explorer.description())


def machine_addresses() -> list[str]:
    """This machine's addresses that other machines may reach it at (not loopback nor
    link-local): the ones its routes go out from and its name's, as far as the standard
    library can tell."""
    found = set()
    for family, probe in ((socket.AF_INET, "192.0.2.1"), (socket.AF_INET6, "2001:db8::1")):
        try:   # a UDP "connection" sends nothing: it only picks the outgoing address
            with socket.socket(family, socket.SOCK_DGRAM) as udp:
                udp.connect((probe, 9))
                found.add(udp.getsockname()[0])
        except OSError:
            pass
    try:
        found |= {info[4][0] for info in socket.getaddrinfo(socket.gethostname(), None)}
    except OSError:
        pass
    addresses = [ipaddress.ip_address(text.split("%")[0]) for text in found]
    return [str(address) for address in sorted(addresses, key=lambda a: (a.version, a))
            if not (address.is_loopback or address.is_link_local or address.is_unspecified)]


def served_urls(host: str, port: int) -> list[str]:
    """The addresses to open the explorer at: where every address is served, this
    machine's own (a browser cannot open 0.0.0.0), else the one served."""
    if ipaddress.ip_address(host).is_unspecified:
        hosts = [address for address in machine_addresses()
                 if ":" not in address or ipaddress.ip_address(host).version == 6]
        hosts = hosts or ["127.0.0.1" if ":" not in host else "::1"]
    else:
        hosts = [host]
    return [f"http://{host_and_port(name, port)}/" for name in hosts]


def serve(source: str, host: str = "127.0.0.1", port: int = 8000,
          size: tuple[int, int] | None = None, ready: Any = None) -> None:
    """Serve the explorer of `source` until interrupted; `ready(server)` is called once it
    listens (tests and the command line print its address). Where every address is served,
    the addresses of this machine to open it at are printed too."""
    from wgshade.serve.explorer import Explorer

    explorer = Explorer(source, size=size)
    try:
        server = ExplorerServer((host, port), explorer)
    except OSError as error:
        raise InputError(f"cannot listen on {host_and_port(host, port)} "
                         f"({error.strerror or error})") from None
    with server:
        if ready is not None:
            ready(server)
        bound, bound_port = server.server_address[:2]
        if ipaddress.ip_address(bound).is_unspecified:
            print("open it at " + " or ".join(served_urls(bound, bound_port)), flush=True)
        server.serve_forever()
