"""wgshade in a notebook executed by nbclient: a picture displays as a PNG, and the explorer
as widgets whose settings change the picture."""

from __future__ import annotations

import base64
import io
import os

import nbformat
import numpy as np
from nbclient import NotebookClient
from paths import SCENES
from PIL import Image

SCENE = os.path.abspath(os.path.join(SCENES,
                                     "four_modes.ray"))

CELLS = [
    "import numpy as np\nimport wgshade\nfrom wgshade.formats.rayfile import load_scene\n"
    f"scene = load_scene({SCENE!r})",
    "wgshade.show(scene, size=(64, 48), mode='gouraud')",
    f"explorer = wgshade.explore({SCENE!r}, size=(64, 48))\nexplorer",
    "before = explorer.images.children[0].value\n"
    "explorer.controls['mode'].value = 'flat'\n"
    "explorer.controls['light.x'].value = -3.0\n"
    "after = explorer.images.children[0].value\n"
    "assert before != after and explorer.explorer.state['mode'] == 'flat'\n"
    "explorer.set(gamma='bright')\n"
    "assert 'gamma' in explorer.error.value and explorer.images.children[0].value == after\n"
    "print('changed', explorer.explorer.state['light'])",
]


def test_a_notebook_shows_a_picture_and_an_explorer(tmp_path):
    notebook = nbformat.v4.new_notebook()
    notebook.cells = [nbformat.v4.new_code_cell(source) for source in CELLS]
    NotebookClient(notebook, timeout=180, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    picture = notebook.cells[1].outputs[0]["data"]
    shown = np.asarray(Image.open(io.BytesIO(base64.b64decode(picture["image/png"]))))
    from wgshade.formats.rayfile import load_scene
    from wgshade.renderer import Renderer

    expected = Renderer().render(load_scene(SCENE), size=(64, 48), mode="gouraud")
    assert np.array_equal(shown, expected)
    assert "<wgshade picture 64x48>" in picture["text/plain"]
    widget = notebook.cells[2].outputs[0]["data"]
    assert "application/vnd.jupyter.widget-view+json" in widget
    assert "changed [-3.0" in notebook.cells[3].outputs[0]["text"]
