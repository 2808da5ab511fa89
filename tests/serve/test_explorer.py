"""wgshade serve: the explorer's settings render what its downloaded scene file renders; bad
and hostile requests change nothing; stale requests are dropped; uploads stay confined."""

from __future__ import annotations

import gzip
import json
import os
import random
import socket
import threading
import time
import urllib.error
import urllib.request

import numpy as np
import pytest
from paths import SCENES
from PIL import Image

from wgshade.cli import main
from wgshade.serve.explorer import Explorer
from wgshade.serve.server import ExplorerServer


@pytest.fixture
def server(renderer):
    # a Renderer of its own (on the suite's device): what earlier tests left in the shared
    # one's caches is no part of what these tests compare
    from wgshade.renderer import Renderer

    own = Renderer(device=renderer.device)
    explorer = Explorer(os.path.join(SCENES, "brass.ray"), own, size=(96, 72))
    running = ExplorerServer(("127.0.0.1", 0), explorer)
    thread = threading.Thread(target=running.serve_forever, daemon=True)
    thread.start()
    yield running
    running.shutdown()
    running.server_close()


def address(server: ExplorerServer, path: str) -> str:
    host, port = server.server_address[:2]
    return f"http://{host}:{port}{path}"


def call(server: ExplorerServer, path: str, body: bytes | None = None,
         headers: dict[str, str] | None = None) -> tuple[int, bytes]:
    request = urllib.request.Request(address(server, path), data=body, headers=headers or {},
                                     method="POST" if body is not None else "GET")
    try:
        with urllib.request.urlopen(request, timeout=60) as answer:
            return answer.status, answer.read()
    except urllib.error.HTTPError as error:
        return error.code, error.read()


def frame(body: bytes) -> dict:
    """A render's answer read as its format is written down: a 4-byte little-endian length,
    that many bytes of JSON, then each pane's width x height x 4 bytes of RGBA, top row
    first."""
    length = int.from_bytes(body[:4], "little")
    document = json.loads(body[4:4 + length])
    offset = 4 + length
    for pane in document["panes"]:
        size = pane["height"] * pane["width"] * 4
        pane["pixels"] = np.frombuffer(body[offset:offset + size], np.uint8).reshape(
            pane["height"], pane["width"], 4)
        offset += size
    assert offset == len(body)
    return document


def render(server: ExplorerServer, settings: dict, seq: int = 1, session: str = ""
           ) -> dict:
    status, body = call(server, f"/api/render?session={session}",
                        json.dumps({"seq": seq, "settings": settings}).encode())
    assert status == 200, body[:200]
    return json.loads(body) if body.startswith(b"{") else frame(body)


def pictures(document: dict) -> list[np.ndarray]:
    return [pane["pixels"] for pane in document["panes"]]


MOVED = {"mode": "gouraud", "compare": "phong", "light": [2.5, -7.0, 6.0],
         "light_colour": [0.9, 0.8, 0.7], "eye": [1.0, -38.0, 7.0], "fov": 14.0,
         "gamma": 1.3, "normalise": "clamp", "specular": "blinn", "object": 2,
         "preset": "cbrass"}


def test_the_page_renders_what_its_scene_file_renders(server, tmp_path):
    document = render(server, MOVED)
    document = render(server, {"specpow": 6.0, "diffuse": [0.2, 0.5, 0.3]}, seq=2)
    gouraud, phong = pictures(document)
    assert [pane["mode"] for pane in document["panes"]] == ["gouraud", "phong"]
    assert document["state"]["ambient"] == [0.17, 0.10, 0.01]   # cbrass's, then changed
    status, text = call(server, "/api/scene.ray")
    assert status == 200
    (tmp_path / "explored.ray").write_bytes(text)
    for mode, shown in (("gouraud", gouraud), ("phong", phong)):
        out = tmp_path / f"{mode}.png"
        assert main(["render", str(tmp_path / "explored.ray"), "--mode", mode, "-o",
                     str(out)]) == 0
        again = np.asarray(Image.open(out)).astype(int)
        assert np.abs(again - shown.astype(int)).max() <= 1, mode
    # the settings did change the picture: the shipped scene renders otherwise
    original = tmp_path / "original.png"
    assert main(["render", os.path.join(SCENES, "brass.ray"), "--size", "96x72", "-o",
                 str(original)]) == 0
    assert np.abs(np.asarray(Image.open(original)).astype(int) - phong).max() > 20


def test_bad_requests_say_why_and_change_nothing(server, tmp_path):
    before = json.loads(call(server, "/api/state")[1])["state"]
    bad = [
        ("/api/render", json.dumps({"settings": {"gamma": "x"}}).encode(), "gamma"),
        ("/api/render", json.dumps({"settings": {"mode": "sketch"}}).encode(), "mode"),
        ("/api/render", json.dumps({"settings": {"eye": [0, 0]}}).encode(), "eye"),
        ("/api/render", json.dumps({"settings": {"fov": 1e9}}).encode(), "fov"),
        ("/api/render", json.dumps({"settings": {"object": 99}}).encode(), "object"),
        ("/api/render", json.dumps({"settings": {"colour": 1}}).encode(), "unknown setting"),
        ("/api/render", json.dumps({"settings": {"look": [0, -38, 7], "eye": [0, -38, 7]}}
                                   ).encode(), "coincide"),
        ("/api/render", json.dumps({"settings": {"width": 20000}}).encode(), "width"),
        ("/api/render", b"{not json", "not JSON"),
        ("/api/render", json.dumps([1, 2]).encode(), "object"),
        ("/api/pick", json.dumps({"x": "a"}).encode(), "pick"),
        ("/api/upload?name=evil.sh", b"rm -rf /", "upload a scene or mesh file"),
        ("/api/upload?name=broken.ray", b"sphere 1 0 0\n", "broken.ray"),
        # (a burst's random bytes that began with '#' were a scene of nothing, which the
        # session then showed: the burst's test saw its object gone, now and then)
        ("/api/upload?name=empty.ray", b"# \x01\x02 nothing here", "no objects"),
    ]
    for path, body, words in bad:
        status, answer = call(server, path, body)
        assert status == 400, (path, body)
        assert words in json.loads(answer)["error"], (words, answer)
    assert call(server, "/api/nothing")[0] == 404
    host, port = server.server_address[:2]
    with socket.create_connection((host, port), timeout=10) as raw:   # a body said to be 1 GB
        raw.sendall(f"POST /api/render HTTP/1.1\r\nHost: {host}:{port}\r\n"
                    "Content-Length: 1000000000\r\n\r\n{}".encode())
        answer = b""
        while chunk := raw.recv(4096):   # the server answers, then closes the connection
            answer += chunk
    assert b" 400 " in answer.split(b"\r\n")[0] and b"over" in answer
    after = json.loads(call(server, "/api/state")[1])["state"]
    assert after == before


def test_an_upload_reads_nothing_outside_itself(server, tmp_path):
    secret = tmp_path / "secret.ray"
    secret.write_text("light 1 point 0 -5 5\n")
    scene = f'#include "{secret}"\nsphere 1 0 0 0\n'.encode()
    status, answer = call(server, "/api/upload?name=sneaky.ray", scene)
    assert status == 400 and "secret.ray" in json.loads(answer)["error"]
    assert json.loads(call(server, "/api/state")[1])["name"] == "brass.ray"
    import trimesh

    mesh = tmp_path / "ball.obj"
    trimesh.creation.icosphere(subdivisions=2).export(str(mesh))
    status, answer = call(server, "/api/upload?name=ball.obj", mesh.read_bytes())
    assert status == 200, answer
    document = render(server, {"compare": "flat"})
    assert document["name"] == "ball.obj" and len(document["objects"]) == 1
    smooth, flat = pictures(document)
    assert smooth.shape == (512, 512, 4) and smooth[256, 256, :3].max() > 40
    assert np.abs(smooth.astype(int) - flat).max() > 10


def test_a_burst_of_hostile_requests_leaves_it_serving(server):
    first = render(server, {"mode": "phong"})
    expected = pictures(first)[0]
    generator = random.Random(7)
    names = ["mode", "gamma", "eye", "light", "object", "width", "preset", "x", "", "__class__"]
    values = [None, True, -1, 1e308, float("nan"), "phong", [1, 2, 3], [[1]], {"a": 1},
              "\x00" * 50, 2 ** 70]
    host, port = server.server_address[:2]

    def hostile(index: int) -> None:
        kind = index % 4
        if kind == 0:   # raw bytes on the socket
            with socket.create_connection((host, port), timeout=10) as raw:
                raw.sendall(bytes(generator.getrandbits(8) for _ in range(200)))
                raw.settimeout(2)
                try:
                    raw.recv(100)
                except OSError:
                    pass
        elif kind == 1:
            settings = {generator.choice(names): generator.choice(values)}
            body = json.dumps({"seq": index, "settings": settings},
                              default=str).replace("NaN", "1e999").encode()
            call(server, "/api/render", body)
        elif kind == 2:
            call(server, generator.choice(["/api/pick", "/api/upload?name=a.ray", "/../../etc",
                                           "/api/render"]),
                 bytes(generator.getrandbits(8) for _ in range(64)))
        else:
            call(server, "/" + "a" * generator.randint(1, 3000))

    threads = [threading.Thread(target=hostile, args=(index,)) for index in range(300)]
    for thread in threads:
        thread.start()
    deadline = time.monotonic() + 300
    for thread in threads:
        thread.join(timeout=max(deadline - time.monotonic(), 0.0))
    assert not any(thread.is_alive() for thread in threads), "the burst is still running"
    # (some of the burst were good settings: the first ones again give the first picture)
    again_document = render(server, first["state"], seq=10 ** 6)
    again = pictures(again_document)[0]
    changed = {key: (value, again_document["state"].get(key)) for key, value in
               first["state"].items() if again_document["state"].get(key) != value}
    off = np.abs(again.astype(int) - expected).max(axis=-1)
    assert np.array_equal(again, expected), (
        f"{(off > 0).sum()} pixels differ, by up to {off.max()} levels; settings that "
        f"differ: {changed}")


def test_requests_overtaken_while_waiting_are_dropped(server):
    answers: dict[int, dict] = {}

    def send(seq: int) -> None:
        answers[seq] = render(server, {"specpow": 10.0 + seq}, seq=seq, session="racer")

    with server.explorer.lock:   # the renderer is busy: both requests wait
        first = threading.Thread(target=send, args=(1,))
        first.start()
        time.sleep(0.3)
        second = threading.Thread(target=send, args=(2,))
        second.start()
        time.sleep(0.3)
    first.join(30)
    second.join(30)
    assert answers[1].get("stale") is True or answers[2].get("stale") is True
    rendered = [answer for answer in answers.values() if not answer.get("stale")]
    assert len(rendered) == 1 and rendered[0]["seq"] == 2


def test_pick_names_the_object_under_a_pixel(server):
    render(server, {"eye": [0.0, -30.0, 0.0], "look": [0.0, 0.0, 0.0], "fov": 60.0})
    found = []
    for x in range(0, 96, 4):
        status, answer = call(server, "/api/pick", json.dumps({"x": x, "y": 36}).encode())
        assert status == 200
        found.append(json.loads(answer)["object"])
    assert found[0] is None and sorted({f for f in found if f is not None}) == [0, 1, 2, 3, 4]


def test_requests_for_another_host_or_from_another_site_are_refused(server, tmp_path):
    port = server.server_address[1]
    before = call(server, "/api/state")[1]
    for host in ("evil.example", f"evil.example:{port}", "127.0.0.1", f"127.0.0.1:{port + 1}",
                 f"localhost.evil.example:{port}", f"127.0.0.2:{port}", f"[::1]x:{port}", ""):
        status, answer = call(server, "/api/scene.ray", headers={"Host": host})
        assert status == 403 and "host" in json.loads(answer)["error"], host
    for host in (f"127.0.0.1:{port}", f"localhost:{port}", f"LocalHost:{port}"):
        assert call(server, "/api/scene.ray", headers={"Host": host})[0] == 200, host
    upload = b'sphere 1 0 0 0\nlight 1 point 0 -5 5\n'
    foreign = [{"Origin": "http://evil.example"}, {"Origin": "null"},
               {"Origin": f"https://127.0.0.1:{port}"},
               {"Origin": f"http://127.0.0.1:{port}", "Sec-Fetch-Site": "cross-site"}]
    for headers in foreign:
        for path, body in (("/api/upload?name=mine.ray", upload),
                           ("/api/render", json.dumps({"settings": {"gamma": 2.0}}).encode()),
                           ("/api/pick", json.dumps({"x": 1, "y": 1}).encode())):
            status, answer = call(server, path, body, headers)
            assert status == 403 and "another site" in json.loads(answer)["error"], headers
    assert call(server, "/api/state")[1] == before   # nothing changed
    same_site = {"Origin": f"http://127.0.0.1:{port}", "Sec-Fetch-Site": "same-origin"}
    assert call(server, "/api/render", json.dumps({"settings": {"gamma": 2.0}}).encode(),
                same_site)[0] == 200
    assert call(server, "/api/upload?name=mine.ray", upload, same_site)[0] == 200


@pytest.mark.parametrize("bound, allowed, refused", [
    ("127.0.0.1", ["127.0.0.1:8000", "localhost:8000"],
     ["evil.example:8000", "192.0.2.7:8000", "127.0.0.1:8001", "127.0.0.1"]),
    ("::1", ["[::1]:8000", "[0:0:0:0:0:0:0:1]:8000", "localhost:8000"],
     ["::1:8000", "[::1]", "evil.example:8000", "127.0.0.1:8000"]),
    ("0.0.0.0", ["192.0.2.7:8000", "[fd00::2]:8000", "localhost:8000"],
     ["evil.example:8000", "192.0.2.7:8001"]),
])
def test_the_host_names_a_served_address_answers_to(bound, allowed, refused):
    from wgshade.serve.server import HostNames

    names = HostNames(bound, bound, 8000)
    assert all(names.allows(header) for header in allowed), allowed
    assert not any(names.allows(header) for header in refused), refused


def test_a_refused_request_changes_nothing_it_named(server):
    render(server, {"diffuse": [0.2, 0.5, 0.3]})
    shown = render(server, {}, seq=2)
    refused = {"polygons": "ico 1 (80)", "width": 16, "height": 2048}   # no picture: fov
    status, answer = call(server, "/api/render", json.dumps(
        {"seq": 3, "settings": refused}).encode())
    assert status == 400 and "field of view" in json.loads(answer)["error"]
    status, state = call(server, "/api/state")
    assert status == 200 and json.loads(state)["state"] == shown["state"]
    again = render(server, {}, seq=4)
    assert np.array_equal(pictures(again)[0], pictures(shown)[0])
    # the same tessellation asked for alone is taken, and the diffuse edit stays
    cut = render(server, {"polygons": "ico 1 (80)"}, seq=5)
    assert cut["state"]["polygons"] == "ico 1 (80)"
    assert cut["state"]["diffuse"] == [0.2, 0.5, 0.3]
    assert not np.array_equal(pictures(cut)[0], pictures(shown)[0])


def test_an_upload_includes_no_python_file_nor_one_of_pythons_folders(server, tmp_path):
    import sys

    secret = tmp_path / "secret.py"
    secret.write_text("light 1 point 0 -5 5\nTOKEN = 'do not show'\n")
    venv_file = os.path.join(sys.prefix, "pyvenv.cfg")
    for outside in (str(secret), os.__file__, venv_file):
        if not os.path.isfile(outside):
            continue
        scene = f'#include "{outside}"\nsphere 1 0 0 0\n'.encode()
        status, answer = call(server, "/api/upload?name=sneaky.ray", scene)
        error = json.loads(answer)["error"]
        assert status == 400 and "outside the files it may read" in error, (outside, error)
        assert "TOKEN" not in error
    assert json.loads(call(server, "/api/state")[1])["name"] == "brass.ray"


@pytest.mark.parametrize("extension", ["ply", "stl", "off", "glb", "gltf"])
def test_an_upload_of_each_mesh_format_loads_confined(server, extension, tmp_path):
    import trimesh

    mesh = trimesh.creation.icosphere(subdivisions=1)
    path = tmp_path / f"ball.{extension}"
    if extension == "gltf":   # one file: its buffers inside it
        path.write_bytes(trimesh.exchange.gltf.export_gltf(
            trimesh.Scene(mesh), embed_buffers=True)["model.gltf"])
    else:
        mesh.export(str(path))
    status, answer = call(server, f"/api/upload?name=ball.{extension}", path.read_bytes())
    assert status == 200, answer
    assert json.loads(answer)["objects"] and json.loads(answer)["name"] == f"ball.{extension}"


def state_of(server: ExplorerServer, session: str) -> dict:
    status, body = call(server, f"/api/state?session={session}")
    assert status == 200, body
    return json.loads(body)


def test_each_page_has_its_own_scene_and_settings(server, tmp_path):
    starting = state_of(server, "b")["state"]
    first_b = render(server, {"light": [1.0, -5.0, 5.0]}, session="b")
    render(server, {"mode": "flat", "gamma": 2.2, "compare": "gouraud"}, session="a")
    again_b = render(server, {}, seq=2, session="b")
    assert again_b["state"] == first_b["state"]
    assert all(np.array_equal(again, first) for again, first in
               zip(pictures(again_b), pictures(first_b), strict=True))
    assert state_of(server, "c")["state"] == starting   # a new page: the scene as started
    assert state_of(server, "a")["state"]["gamma"] == 2.2
    import trimesh

    mesh = tmp_path / "ball.obj"
    trimesh.creation.icosphere(subdivisions=2).export(str(mesh))
    assert call(server, "/api/upload?name=ball.obj&session=a", mesh.read_bytes())[0] == 200
    assert state_of(server, "a")["name"] == "ball.obj"
    assert state_of(server, "b")["name"] == "brass.ray"
    assert b"ball" not in call(server, "/api/scene.ray?session=b")[1]
    # one device: every page's explorer renders with the server's one renderer
    assert server.sessions.get("a").renderer is server.sessions.get("b").renderer \
        is server.explorer.renderer


def test_two_pages_dragging_at_once_each_see_their_own_light(server):
    seen: dict[str, list[float]] = {"a": [], "b": []}

    def drag(session: str, start: float) -> None:
        for step in range(12):   # a move, then a picture of no change (a slider elsewhere)
            render(server, {"light": [start + 0.2 * step, -6.0, 5.0]}, seq=2 * step + 1,
                   session=session)
            answer = render(server, {}, seq=2 * step + 2, session=session)
            seen[session].append(answer["state"]["light"][0])

    threads = [threading.Thread(target=drag, args=(name, start))
               for name, start in (("a", -3.0), ("b", 3.0))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(120)
    assert seen["a"] == pytest.approx([-3.0 + 0.2 * step for step in range(12)])
    assert seen["b"] == pytest.approx([3.0 + 0.2 * step for step in range(12)])


def test_the_least_recently_used_sessions_are_dropped(server, tmp_path):
    sessions = server.sessions
    sessions.limit, sessions.uploaded_limit = 3, 1
    starting = state_of(server, "fresh")["state"]["gamma"]
    for index, name in enumerate(["s0", "s1", "s2", "s3"]):
        render(server, {"gamma": 1.5 + 0.1 * index}, session=name)
    assert len(sessions) == 3
    assert state_of(server, "s0")["state"]["gamma"] == starting   # dropped: afresh
    assert [state_of(server, name)["state"]["gamma"] for name in ("s1", "s2", "s3")] == \
        pytest.approx([1.6, 1.7, 1.8])
    scene = b"light 1 point 0 -5 5\nsphere 1 0 0 0\n"
    assert call(server, "/api/upload?name=one.ray&session=s1", scene)[0] == 200
    folder = sessions._kept["s1"].folder
    assert folder is not None and os.path.isdir(folder)
    assert call(server, "/api/upload?name=two.ray&session=s2", scene)[0] == 200
    assert state_of(server, "s1")["name"] == "brass.ray"   # one page with an upload kept
    assert state_of(server, "s2")["name"] == "two.ray" and not os.path.exists(folder)
    # a refused request keeps no session
    status, _ = call(server, "/api/render?session=new", json.dumps(
        {"seq": 1, "settings": {"gamma": "x"}}).encode())
    assert status == 400 and "new" not in sessions._kept
    assert call(server, "/api/state?session=../x")[0] == 400


def test_pictures_come_as_rgba_rows_gzipped_where_asked_for(server, renderer):
    from wgshade.formats.rayfile import load_scene
    from wgshade.renderer import Renderer

    body = json.dumps({"seq": 1, "settings": {"compare": "flat"}}).encode()
    request = urllib.request.Request(address(server, "/api/render?session=z"), data=body,
                                     headers={"Accept-Encoding": "gzip"})
    with urllib.request.urlopen(request, timeout=60) as answer:
        assert answer.headers["Content-Type"] == "application/x-wgshade-frame"
        assert answer.headers["Content-Encoding"] == "gzip"
        document = frame(gzip.decompress(answer.read()))
    plain = render(server, {}, seq=2, session="z")
    assert [pane["mode"] for pane in document["panes"]] == ["phong", "flat"]
    scene = load_scene(os.path.join(SCENES, "brass.ray"))
    own = Renderer(device=renderer.device)
    for pane, again in zip(document["panes"], plain["panes"]):
        expected = own.render(scene, size=(96, 72), mode=pane["mode"])
        assert np.array_equal(pane["pixels"], expected) and np.array_equal(again["pixels"],
                                                                            expected)
