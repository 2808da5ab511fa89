"""wgshade serve's listening: a busy port or an address it cannot take is a one-line error
and exit 2; the IPv6 loopback is served."""

from __future__ import annotations

import json
import os
import socket
import threading
import urllib.request

import pytest
from paths import SCENES

from wgshade.cli import main
from wgshade.serve.explorer import Explorer
from wgshade.serve.server import ExplorerServer

BRASS = os.path.join(SCENES, "brass.ray")


def test_a_busy_port_is_a_one_line_error(capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert main(["serve", BRASS, "--port", str(port)]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith(f"wgshade: error: cannot listen on 127.0.0.1:{port} (")
    assert len(error.splitlines()) == 1


def test_an_address_it_cannot_take_is_a_one_line_error(capsys):
    assert main(["serve", BRASS, "--host", "no-such-host.invalid", "--port", "8765"]) == 2
    error = capsys.readouterr().err.strip().splitlines()[-1]   # after the warning of a host
    assert error.startswith("wgshade: error: cannot listen on no-such-host.invalid:8765 (")


def ipv6_loopback() -> bool:
    try:
        with socket.socket(socket.AF_INET6) as probe:
            probe.bind(("::1", 0))
        return True
    except OSError:
        return False


@pytest.mark.skipif(not ipv6_loopback(), reason="this machine has no IPv6 loopback")
def test_the_ipv6_loopback_is_served(renderer):
    server = ExplorerServer(("::1", 0), Explorer(BRASS, renderer, size=(32, 24)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        port = server.server_address[1]
        with urllib.request.urlopen(f"http://[::1]:{port}/api/state", timeout=60) as answer:
            assert answer.status == 200
            assert json.loads(answer.read())["name"] == "brass.ray"
    finally:
        server.shutdown()
        server.server_close()


def test_every_address_served_is_printed_as_this_machines_addresses():
    from wgshade.serve.server import served_urls

    assert served_urls("127.0.0.1", 8000) == ["http://127.0.0.1:8000/"]
    assert served_urls("::1", 8000) == ["http://[::1]:8000/"]
    for wildcard in ("0.0.0.0", "::"):
        urls = served_urls(wildcard, 8000)
        assert urls and not any("0.0.0.0" in url or "[::]" in url for url in urls)
        for url in urls:   # each an address of this machine: a socket can be bound to it
            host = url.removeprefix("http://").rsplit(":", 1)[0].strip("[]")
            family = socket.AF_INET6 if ":" in host else socket.AF_INET
            with socket.socket(family) as probe:
                probe.bind((host, 0))


def test_the_page_has_an_icon(renderer):
    server = ExplorerServer(("127.0.0.1", 0), Explorer(BRASS, renderer, size=(32, 24)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        port = server.server_address[1]
        for path in ("/favicon.ico", "/favicon.svg"):
            with urllib.request.urlopen(f"http://127.0.0.1:{port}{path}", timeout=60) as answer:
                assert answer.status == 200
                assert answer.headers["Content-Type"] == "image/svg+xml"
                assert answer.read().startswith(b"<svg")
    finally:
        server.shutdown()
        server.server_close()


def test_the_notebooks_gamma_refusal_names_the_sliders_range():
    import re

    from wgshade.serve.notebook import explore

    widget = explore(BRASS, size=(32, 24))
    slider = widget.controls["gamma"]
    widget.set(gamma=slider.max + 1.0)
    low, high = map(float, re.search(r"from ([\d.]+) to ([\d.]+)", widget.error.value).groups())
    assert (low, high) == (slider.min, slider.max)
