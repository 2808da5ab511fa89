"""The numpy twin of Rayshade's image textures (wgshade/model/images.py, textures.py's image
branch) against values worked out by hand from imagetext.c, image.c and textaux.c."""

from __future__ import annotations

import numpy as np
import pytest

from wgshade.model.images import image_values, tiled_out
from wgshade.model.textures import textured
from wgshade.scene.errors import InputError
from wgshade.scene.materials import Material
from wgshade.scene.textures import (
    IMAGE_COMPONENTS,
    TEXTURE_VALUES,
    Mapping,
    SolidTexture,
    TextureImage,
)

# 2 x 2, row 0 at v = 0: red, green / blue, white
RGB = TextureImage(np.array([[[255, 0, 0], [0, 255, 0]], [[0, 0, 255], [255, 255, 255]]],
                            np.uint8), name="rgb")
GREY = TextureImage(np.array([[[51], [102]], [[153], [204]]], np.uint8), name="grey")
MATERIAL = Material(ambient=(0.1, 0.2, 0.3), diffuse=(0.4, 0.5, 0.6), specular=(0.7, 0.8, 0.9),
                    specpow=10.0, reflect=0.5, transp=0.4, index=1.3, body=(0.5, 0.5, 0.5))


def image_texture(image: TextureImage, component: str = "colour", hi: float = 1.0,
                  lo: float = 0.0, smooth: bool = False, tile: tuple[float, float] = (0, 0),
                  surface: Material | None = None) -> SolidTexture:
    values = dict(component=IMAGE_COMPONENTS.index(component), hi=hi, lo=lo,
                  smooth=float(smooth), tileu=tile[0], tilev=tile[1])
    return SolidTexture("image", values=tuple(values[name] for name in TEXTURE_VALUES["image"]),
                        surface=surface, mapping=Mapping("planar"), image=image)


def at_uv(texture: SolidTexture, *uv: tuple[float, float]):
    u, v = np.array(uv, np.float64).T
    return image_values(texture, u, v)


def test_nearest_pixels_repeat_over_the_plane():
    applied, colours, alpha, _ = at_uv(image_texture(RGB), (0.25, 0.25), (0.75, 0.25),
                                       (0.25, 0.75), (1.25, -0.75), (0.999, 0.999))
    np.testing.assert_allclose(colours, [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 0], [1, 1, 1]])
    assert applied.all() and (alpha == 1.0).all()


def test_smooth_blends_the_next_pixels_the_last_with_the_first():
    _, colours, _, _ = at_uv(image_texture(RGB, smooth=True), (0.25, 0.25), (0.5, 0.25),
                             (0.875, 0.5), (0.75, 0.75))
    # (all four by a quarter; green and white by half; white 1/4 and blue 3/4 (x wraps);
    # all four again, each side wrapping)
    np.testing.assert_allclose(colours, [[0.5, 0.5, 0.5], [0.5, 1, 0.5], [0.25, 0.25, 1],
                                         [0.5, 0.5, 0.5]])


def test_range_takes_the_pixel_into_lo_to_hi_but_for_the_colour_component():
    _, diffuse, _, _ = at_uv(image_texture(RGB, "diffuse", hi=2.0, lo=0.5), (0.25, 0.25))
    np.testing.assert_allclose(diffuse, [[2.0, 0.5, 0.5]])
    _, colour, _, _ = at_uv(image_texture(RGB, hi=2.0, lo=0.5), (0.25, 0.25))
    np.testing.assert_allclose(colour, [[1, 0, 0]])


@pytest.mark.parametrize("tile,uv,out", [
    ((0, 0), (7.5, -3.2), False),
    ((1, 1), (0.5, 0.5), False), ((1, 1), (1.5, 0.5), True), ((1, 1), (0.5, -0.1), True),
    ((0, 1), (9.0, 0.5), False), ((0, 1), (0.5, 2.0), True),
    ((0, -1), (0.5, 0.5), True), ((0, -1), (0.5, 1.5), False),
    ((-1, -1), (0.5, 0.5), True), ((-1, -1), (1.5, 0.5), False), ((-1, -1), (0.5, 1.5), False),
    ((2, -1), (1.0, 1.5), False), ((2, -1), (1.0, 0.5), True), ((2, -1), (3.0, 1.5), True),
    ((0.0005, 1), (5.0, 0.5), False),   # (within 0.001 of 0: as 0)
])
def test_tile_value(tile, uv, out):
    assert tiled_out(*tile, np.array(uv[0]), np.array(uv[1])) == out


def surface_at(texture: SolidTexture, point=(0.25, 0.25, 0.0)):
    points = np.array([point], np.float64)
    return textured(replace_textures(texture), points, np.array([[0.0, 0.0, 1.0]]))


def replace_textures(texture: SolidTexture) -> Material:
    from dataclasses import replace

    return replace(MATERIAL, textures=(texture,))


def test_the_colour_component_scales_ambient_diffuse_and_specular():
    at = surface_at(image_texture(RGB)).at
    np.testing.assert_allclose(at.ambient, [[0.1, 0, 0]])
    np.testing.assert_allclose(at.diffuse, [[0.4, 0, 0]])
    np.testing.assert_allclose(at.specular, [[0.7, 0, 0]])
    np.testing.assert_allclose(at.body, [[0.5, 0.5, 0.5]])


def test_textsurf_takes_the_place_of_the_surface_for_the_colour_component_only():
    gold = Material(ambient=(0.2, 0.2, 0.2), diffuse=(0.9, 0.7, 0.1), specular=(1, 1, 1))
    found = surface_at(image_texture(RGB, surface=gold), (0.75, 0.75, 0.0))   # white
    np.testing.assert_allclose(found.at.diffuse, [[0.9, 0.7, 0.1]])
    assert found.surface[0] == 1
    outside = surface_at(image_texture(RGB, surface=gold, tile=(1, 1)), (1.5, 0.5, 0.0))
    np.testing.assert_allclose(outside.at.diffuse, [[0.4, 0.5, 0.6]])
    assert outside.surface[0] == 0
    ambient = surface_at(image_texture(RGB, "ambient", surface=gold)).at
    np.testing.assert_allclose(ambient.ambient, [[0.1, 0, 0]])
    np.testing.assert_allclose(ambient.diffuse, [[0.4, 0.5, 0.6]])


@pytest.mark.parametrize("component,point,name,expected", [
    ("ambient", (0.25, 0.25), "ambient", [0.1, 0.0, 0.0]),
    ("specular", (0.75, 0.25), "specular", [0.0, 0.8, 0.0]),
    ("body", (0.25, 0.75), "body", [0.0, 0.0, 0.5]),
])
def test_each_colour_component(component, point, name, expected):
    at = surface_at(image_texture(RGB, component), (*point, 0.0)).at
    np.testing.assert_allclose(getattr(at, name)[0], expected)


@pytest.mark.parametrize("component,point,hi,expected", [
    ("reflect", (0.25, 0.25), 1.0, 0.5 * 0.2),
    ("transp", (0.75, 0.25), 1.0, 0.4 * 0.4),
    ("specpow", (0.25, 0.75), 2.0, 10.0 * 1.2),
    ("index", (0.75, 0.75), 1.0, 1.3 * 0.8),
])
def test_each_number_component_of_a_one_channel_image(component, point, hi, expected):
    at = surface_at(image_texture(GREY, component, hi=hi), (*point, 0.0)).at
    assert getattr(at, component)[0] == pytest.approx(expected)


def test_bump_moves_the_normal_by_the_rise_to_the_next_pixels():
    """At pixel (0, 0) (0.2): 0.4 along u, 0.6 along v: fu 0.2, fv 0.4; MakeBump with the
    planar mapping's dpdu x, dpdv y: n + fu (n x y) - fv (n x x)."""
    normal = surface_at(image_texture(GREY, "bump")).normal[0]
    expected = np.array([-0.2, -0.4, 1.0])
    np.testing.assert_allclose(normal, expected / np.linalg.norm(expected))
    ranged = surface_at(image_texture(GREY, "bump", hi=3.0, lo=1.0)).normal[0]
    expected = np.array([-(1.0 + 0.4), -(1.0 + 0.8), 1.0])
    np.testing.assert_allclose(ranged, expected / np.linalg.norm(expected))


def test_alpha_blends_the_changed_surface_in_and_skips_below_a_thousandth():
    alpha = np.array([[0, 102], [255, 255]], np.uint8)
    image = TextureImage(RGB.colours, alpha, "rgba")
    clear = surface_at(image_texture(image)).at   # alpha 0: unchanged
    np.testing.assert_allclose(clear.diffuse, [[0.4, 0.5, 0.6]])
    part = surface_at(image_texture(image), (0.75, 0.25, 0.0)).at   # green at 0.4
    np.testing.assert_allclose(part.diffuse, [[0.6 * 0.4, 0.5, 0.6 * 0.6]])


def test_one_channel_components_need_one_channel_images():
    with pytest.raises(InputError, match="1 channel"):
        image_texture(RGB, "reflect")
    with pytest.raises(InputError, match="at most"):
        TextureImage(np.zeros((2049, 2048, 1), np.uint8), name="big")
