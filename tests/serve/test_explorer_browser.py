"""The explorer page in a real browser (Debian's headless Chromium through Selenium): load it,
move a slider, drag the light, and read back the picture shown, which must be what
`wgshade render` draws of the page's downloaded scene file."""

from __future__ import annotations

import json
import os
import threading
import time

import numpy as np
import pytest
from PIL import Image
from test_explorer import SCENES, address, call

from wgshade.cli import main
from wgshade.serve.explorer import Explorer
from wgshade.serve.server import ExplorerServer

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"


@pytest.fixture
def browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", "--window-size=1400,1000"):
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    yield driver
    driver.quit()


def settled(driver, server=None, timeout: float = 60.0) -> None:
    """Until the page has no request in flight or waiting and shows a picture (and, given the
    server, its settings have stopped changing)."""
    deadline = time.time() + timeout
    last = None
    while time.time() < deadline:
        if driver.execute_script(
                "const image = document.querySelector('#panes img');"
                "return !inFlight && !pending && image !== null && image.complete"
                " && image.naturalWidth > 0;"):
            if server is None:
                return
            now = call(server, page_api(driver, "state"))[1]
            if now == last:
                return
            last = now
        time.sleep(0.2)
    raise AssertionError("the page never showed a settled picture")


def page_api(driver, action: str) -> str:
    """The path of an action of the page's own session."""
    return f"/api/{action}?session={driver.execute_script('return session;')}"


SHOWN = """
const image = document.querySelector('#panes img');
const canvas = document.createElement('canvas');
canvas.width = image.naturalWidth; canvas.height = image.naturalHeight;
const context = canvas.getContext('2d');
context.drawImage(image, 0, 0);
return [canvas.width, canvas.height,
        Array.from(context.getImageData(0, 0, canvas.width, canvas.height).data)];
"""


def test_the_page_in_chromium_shows_what_its_scene_file_renders(browser, renderer, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    explorer = Explorer(os.path.join(SCENES, "brass.ray"), renderer, size=(160, 120))
    server = ExplorerServer(("127.0.0.1", 0), explorer)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    try:
        browser.get(address(server, "/"))
        settled(browser)
        before = json.loads(call(server, page_api(browser, "state"))[1])["state"]
        gamma = browser.find_element(By.CSS_SELECTOR, "input[data-setting=gamma]")
        for _ in range(30):   # key by key until the slider has moved well down
            gamma.send_keys(Keys.ARROW_LEFT)
            if float(gamma.get_attribute("value")) <= before["gamma"] - 0.25:
                break
        settled(browser, server)
        picture = browser.find_element(By.CSS_SELECTOR, "#panes img")
        ActionChains(browser).move_to_element(picture).click_and_hold().move_by_offset(
            25, -15).move_by_offset(15, -10).release().perform()
        settled(browser, server)
        after = json.loads(call(server, page_api(browser, "state"))[1])["state"]
        assert after["gamma"] == pytest.approx(float(gamma.get_attribute("value")))
        assert after["gamma"] < before["gamma"] - 0.1
        assert after["light"] != before["light"]
        width, height, data = browser.execute_script(SHOWN)
        shown = np.array(data, np.int64).reshape(height, width, 4)
        scene_file = tmp_path / "explored.ray"
        scene_file.write_bytes(call(server, page_api(browser, "scene.ray"))[1])
        assert main(["render", str(scene_file), "-o", str(tmp_path / "again.png")]) == 0
        again = np.asarray(Image.open(tmp_path / "again.png")).astype(np.int64)
        assert shown.shape == again.shape == (120, 160, 4)
        assert np.abs(shown - again).max() <= 1
        assert shown[..., :3].max() > 60   # the brass spheres are there
    finally:
        server.shutdown()
        server.server_close()
