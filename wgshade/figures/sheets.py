"""Contact sheets: rendered panels side by side with a title above each."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

TITLE_HEIGHT = 28


def _font(size: int) -> object:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1 has only the fixed bitmap font
        return ImageFont.load_default()


def title_strip(width: int, text: str, height: int = TITLE_HEIGHT) -> np.ndarray:
    """A white strip with `text` centred in black, as (height, width, 4) uint8."""
    from PIL import Image, ImageDraw

    strip = Image.new("RGBA", (width, height), (255, 255, 255, 255))
    draw = ImageDraw.Draw(strip)
    # The largest font up to half the strip's height that fits the text across the panel.
    size = max(10, height // 2)
    while True:
        font = _font(size)
        left, top, right, bottom = draw.textbbox((0, 0), text, font=font)
        if right - left <= width - 4 or size <= 8:
            break
        size -= 1
    draw.text(((width - (right - left)) / 2 - left, (height - (bottom - top)) / 2 - top), text,
              fill=(0, 0, 0, 255), font=font)
    return np.asarray(strip)


def labelled_row(panels: Sequence[np.ndarray], titles: Sequence[str], gap: int = 4) -> np.ndarray:
    """Panels (all the same height) in a row, each under its title, on a white sheet."""
    height = max(panel.shape[0] for panel in panels)
    columns = []
    for panel, title in zip(panels, titles):
        width = panel.shape[1]
        column = np.full((TITLE_HEIGHT + height, width, 4), 255, np.uint8)
        column[:TITLE_HEIGHT] = title_strip(width, title)
        column[TITLE_HEIGHT:TITLE_HEIGHT + panel.shape[0]] = panel
        columns.append(column)
        columns.append(np.full((TITLE_HEIGHT + height, gap, 4), 255, np.uint8))
    return np.concatenate(columns[:-1], axis=1)
