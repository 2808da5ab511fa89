"""`wgshade demo`: the notes' figures that wgshade reproduces, with an index.html."""

from __future__ import annotations

import html
import os

import numpy as np

from wgshade.figures import (MODE_TITLES, NORMALISE_TITLES, brass_scene, four_modes_scene,
                             overexposed_scene, p0_triangle_scene)
from wgshade.materials import BRASS, BRASS_CAPTIONS
from wgshade.output import encode_image, write_bytes_atomically
from wgshade.renderer import Renderer
from wgshade.sheets import labelled_row


def _figures(renderer: Renderer) -> list[tuple[str, np.ndarray, str]]:
    four = four_modes_scene()
    modes = [renderer.render(four, mode=mode) for mode in MODE_TITLES]
    p0 = p0_triangle_scene()
    p0_panels = [renderer.render(p0, mode=mode) for mode in ("gouraud", "phong")]
    brass = [renderer.render(brass_scene(name)) for name in BRASS]
    bright = overexposed_scene()
    normalised = [renderer.render(bright, normalise=mode) for mode in NORMALISE_TITLES]
    return [
        ("four_modes.png", labelled_row(modes, list(MODE_TITLES.values())),
         "Polygon mesh shading: the same coarse sphere in wire frame, constant, Gouraud and "
         "Phong shading. Constant shading shows the facets; Gouraud shading smooths them but "
         "its highlight is smeared and Mach bands show at the facet edges."),
        ("p0_triangle.png", labelled_row(p0_panels, ["Gouraud", "Phong"]),
         "The notes' triangle: H = N only at P0. Gouraud interpolation averages the highlight "
         "out with the other vertex intensities; Phong interpolation finds it."),
        ("brass.png", labelled_row(brass, list(BRASS)),
         "The five brass surfaces: " + "; ".join(f"{name}: {caption}"
                                                 for name, caption in BRASS_CAPTIONS.items())
         + ". (reflect is stored, not rendered.)"),
        ("normalise.png", labelled_row(normalised, list(NORMALISE_TITLES.values())),
         "Multiple light sources: three coloured lights overexpose a white sphere. Saturating "
         "each channel bleaches the highlights to white; clamping each light at 1/m keeps the "
         "sum in range but dims everything; dividing by the largest channel keeps hue and "
         "saturation at the expense of value; dividing the picture by its peak keeps the "
         "relative brightness of all pixels."),
    ]


def write_demo(folder: str) -> str:
    """Render every figure into `folder` and return the path of its index.html."""
    os.makedirs(folder, exist_ok=True)
    renderer = Renderer()
    items = []
    for name, image, caption in _figures(renderer):
        write_bytes_atomically(os.path.join(folder, name), encode_image(image, ".png"))
        items.append(f'<figure><img src="{name}" alt="{html.escape(name)}">'
                     f"<figcaption>{html.escape(caption)}</figcaption></figure>")
    index = os.path.join(folder, "index.html")
    page = ("<!doctype html><meta charset=utf-8><title>wgshade demo</title>"
            "<style>body{font-family:sans-serif;max-width:1400px;margin:auto}"
            "img{max-width:100%}figure{margin:2em 0}</style>"
            "<h1>wgshade: the notes' figures</h1>\n" + "\n".join(items) + "\n")
    write_bytes_atomically(index, page.encode())
    return index
