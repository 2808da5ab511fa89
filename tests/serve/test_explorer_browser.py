"""The explorer page in a real browser (Debian's headless Chromium through Selenium): load it,
move a slider, drag the light with many pointer moves and release it, and read back the
picture shown, which must be what `wgshade render` draws of the page's downloaded scene
file; two pages keep their own settings; two 512x512 panes fit a 1300 px window; a drag on a
512x512 Phong picture keeps showing pictures (20 or more of its 120 moves)."""

from __future__ import annotations

import json
import math
import os
import threading
import time
from collections.abc import Iterator

import numpy as np
import pytest
from PIL import Image
from test_explorer import SCENES, address, call

from wgshade.cli import main
from wgshade.serve.explorer import Explorer
from wgshade.serve.server import ExplorerServer

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"


def start_browser(profile: str, width: int = 1400, height: int = 1000):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--disable-quic", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run",
                 f"--user-data-dir={profile}", f"--window-size={width},{height}"):
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)


@pytest.fixture
def browser(tmp_path_factory) -> Iterator:
    driver = start_browser(str(tmp_path_factory.mktemp("chromium")))
    yield driver
    driver.quit()


@pytest.fixture
def serving(renderer) -> Iterator:
    """serving(scene, size): a server of its own for the test, stopped after it."""
    servers = []

    def start(scene: str, size: tuple[int, int]) -> ExplorerServer:
        server = ExplorerServer(("127.0.0.1", 0), Explorer(scene, renderer, size=size))
        threading.Thread(target=server.serve_forever, daemon=True).start()
        servers.append(server)
        return server

    yield start
    for server in servers:
        server.shutdown()
        server.server_close()


def settled(driver, server=None, timeout: float = 60.0) -> None:
    """Until the page has no request in flight or waiting and shows a picture (and, given the
    server, its settings have stopped changing)."""
    deadline = time.time() + timeout
    last = None
    while time.time() < deadline:
        if driver.execute_script("return !inFlight && !pending && framesShown > 0;"):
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


def page_state(driver, server) -> dict:
    return json.loads(call(server, page_api(driver, "state"))[1])["state"]


SHOWN = """
const canvas = document.querySelectorAll('#panes canvas')[arguments[0]];
return [canvas.width, canvas.height,
        Array.from(canvas.getContext('2d').getImageData(0, 0, canvas.width, canvas.height).data)];
"""


def drag(driver, element, moves: int, step: tuple[int, int], shift: bool = False,
         move_ms: int = 25) -> None:
    """Press on the element's centre, `moves` pointer moves of `step` CSS pixels each
    (`move_ms` apart), then release: as a mouse does it, through WebDriver's actions."""
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.keys import Keys

    chain = ActionChains(driver, duration=move_ms)   # keeps the keys and the pointer in step
    if shift:
        chain.key_down(Keys.SHIFT)
    chain.move_to_element(element).click_and_hold()
    for _ in range(moves):
        chain.move_by_offset(*step)
    chain.release()
    if shift:
        chain.key_up(Keys.SHIFT)
    chain.perform()


def hover(driver, element, moves: int, step: tuple[int, int]) -> None:
    """Pointer moves over the element with no button held."""
    from selenium.webdriver.common.actions.action_builder import ActionBuilder

    actions = ActionBuilder(driver, duration=25)
    actions.pointer_action.move_to(element)
    for _ in range(moves):
        actions.pointer_action.move_by(*step)
    actions.perform()


def projected_x(state: dict, axes: dict, point: list[float]) -> tuple[float, float]:
    """Where a point is drawn in the picture, in pixels from its centre (x right, y up): the
    pinhole projection with the horizontal field of view `fov`."""
    offset = np.subtract(point, state["eye"])
    depth = offset @ np.array(axes["forward"])
    focal = state["width"] / 2 / math.tan(math.radians(state["fov"]) / 2)
    return (focal * (offset @ np.array(axes["right"])) / depth,
            focal * (offset @ np.array(axes["up"])) / depth)


def test_the_page_in_chromium_shows_what_its_scene_file_renders(browser, serving, tmp_path):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    server = serving(os.path.join(SCENES, "brass.ray"), (160, 120))
    browser.get(address(server, "/"))
    settled(browser)
    before = page_state(browser, server)
    gamma = browser.find_element(By.CSS_SELECTOR, "input[data-setting=gamma]")
    for _ in range(30):   # key by key until the slider has moved well down
        gamma.send_keys(Keys.ARROW_LEFT)
        if float(gamma.get_attribute("value")) <= before["gamma"] - 0.25:
            break
    settled(browser, server)
    drag(browser, browser.find_element(By.CSS_SELECTOR, "#panes canvas"), 10, (3, -2))
    settled(browser, server)
    after = page_state(browser, server)
    assert after["gamma"] == pytest.approx(float(gamma.get_attribute("value")))
    assert after["gamma"] < before["gamma"] - 0.1
    assert after["light"] != before["light"]
    scene_file = tmp_path / "explored.ray"
    scene_file.write_bytes(call(server, page_api(browser, "scene.ray"))[1])
    for index, mode in enumerate([after["mode"], after["compare"]]):
        width, height, data = browser.execute_script(SHOWN, index)
        shown = np.array(data, np.int64).reshape(height, width, 4)
        again_file = tmp_path / f"again-{mode}.png"
        assert main(["render", str(scene_file), "--mode", mode, "-o", str(again_file)]) == 0
        again = np.asarray(Image.open(again_file)).astype(np.int64)
        assert shown.shape == again.shape == (120, 160, 4)
        assert np.abs(shown - again).max() <= 1, mode
        assert shown[..., :3].max() > 60   # the brass spheres are there


def test_a_long_drag_moves_the_light_with_the_pointer_and_lets_go(browser, serving):
    from selenium.webdriver.common.by import By

    server = serving(os.path.join(SCENES, "brass.ray"), (320, 240))
    browser.get(address(server, "/"))
    settled(browser)
    before = page_state(browser, server)
    axes = json.loads(call(server, page_api(browser, "state"))[1])["axes"]
    canvas = browser.find_element(By.CSS_SELECTOR, "#panes canvas")
    scale = canvas.get_property("width") / canvas.rect["width"]   # picture px a CSS px
    requests = browser.execute_script("return sequence;")
    drag(browser, canvas, 60, (2, -1))   # 120 px right and 60 up, in 60 moves
    settled(browser, server)
    after = page_state(browser, server)
    assert browser.execute_script("return sequence;") - requests >= 10   # not 2
    # the light is drawn where the pointer took it: 120 x 60 px on, within a tenth
    x0, y0 = projected_x(before, axes, before["light"])
    x1, y1 = projected_x(before, axes, after["light"])
    assert x1 - x0 == pytest.approx(120 * scale, rel=0.1)
    assert y1 - y0 == pytest.approx(60 * scale, rel=0.1)
    # released: moving over the picture with no button held moves nothing
    hover(browser, canvas, 30, (-3, 2))
    time.sleep(0.5)
    settled(browser, server)
    assert page_state(browser, server)["light"] == after["light"]
    # shift-drag orbits the eye round the look point, at its distance, and lets go too
    drag(browser, canvas, 60, (2, 0), shift=True)
    settled(browser, server)
    orbited = page_state(browser, server)
    assert orbited["light"] == after["light"] and orbited["eye"] != after["eye"]
    assert math.dist(orbited["eye"], orbited["look"]) == pytest.approx(
        math.dist(after["eye"], after["look"]), rel=1e-6)
    hover(browser, canvas, 30, (3, 1))
    time.sleep(0.5)
    settled(browser, server)
    assert page_state(browser, server)["eye"] == orbited["eye"]


def test_two_pages_keep_their_own_settings(browser, serving):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    server = serving(os.path.join(SCENES, "brass.ray"), (96, 72))
    browser.get(address(server, "/"))
    settled(browser)
    first = browser.current_window_handle
    browser.switch_to.new_window("tab")
    browser.get(address(server, "/"))
    settled(browser)
    second_state = page_state(browser, server)
    browser.switch_to.window(first)
    Select(browser.find_element(By.CSS_SELECTOR, "select[data-setting=mode]")
           ).select_by_value("flat")
    settled(browser, server)
    assert page_state(browser, server)["mode"] == "flat"
    browser.switch_to.window(browser.window_handles[-1])
    browser.refresh()   # a new page: the scene as the server started, not the other's
    settled(browser)
    assert page_state(browser, server) == second_state


def test_two_512_panes_fit_a_1300_pixel_window(serving, tmp_path):
    from selenium.webdriver.common.by import By

    server = serving(os.path.join(SCENES, "four_modes.ray"), (512, 512))
    driver = start_browser(str(tmp_path / "profile"), 1300, 900)
    try:
        driver.get(address(server, "/"))
        settled(driver)
        assert page_state(driver, server)["compare"] != "none"   # a fresh page shows two
        page = driver.execute_script("return [document.documentElement.scrollWidth, "
                                     "document.documentElement.clientWidth];")
        assert page[0] <= page[1], page
        panes = driver.find_elements(By.CSS_SELECTOR, "#panes canvas")
        assert len(panes) == 2
        for pane in panes:
            assert pane.rect["x"] + pane.rect["width"] <= page[1]
            assert pane.rect["height"] == pytest.approx(pane.rect["width"], abs=1)
        driver.save_screenshot(os.environ.get("WGSHADE_SCREENSHOT",
                                              str(tmp_path / "explorer-1300.png")))
    finally:
        driver.quit()


def test_dragging_on_a_512_phong_picture_keeps_showing_pictures(browser, serving):
    """A drag of 120 moves shows pictures all along (the old page showed 3), not only at its
    end. How many a second it shows is a figure this prints, not a timed assertion: the
    machine is shared."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    server = serving(os.path.join(SCENES, "four_modes.ray"), (512, 512))
    browser.get(address(server, "/"))
    settled(browser)
    Select(browser.find_element(By.CSS_SELECTOR, "select[data-setting=compare]")
           ).select_by_value("none")
    Select(browser.find_element(By.CSS_SELECTOR, "select[data-setting=mode]")
           ).select_by_value("phong")
    settled(browser, server)
    canvas = browser.find_element(By.CSS_SELECTOR, "#panes canvas")
    assert canvas.get_property("width") == 512
    shown = browser.execute_script("return framesShown;")
    started = time.perf_counter()
    drag(browser, canvas, 120, (1, 0), move_ms=25)   # 3 s of moves, 40 a second
    elapsed = time.perf_counter() - started
    pictures = browser.execute_script("return framesShown;") - shown
    print(f"\n512x512 phong drag in Chromium: {pictures / elapsed:.1f} pictures a second over "
          f"{elapsed:.1f} s")
    assert pictures >= 20, pictures
