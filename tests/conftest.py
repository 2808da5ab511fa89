from __future__ import annotations

import pytest

from wgshade.renderer import Renderer

pytest_plugins = ["pytester"]   # the golden-picture plugin's own tests


@pytest.fixture(scope="session")
def renderer() -> Renderer:
    return Renderer()
