"""`wgshade demo`: the notes' figures that wgshade reproduces, with an index.html.

Every figure comes from a scene file in scenes/; plots are skipped (and said so) when
matplotlib is not installed.
"""

from __future__ import annotations

import html
import os
import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from wgshade.figures.sheets import labelled_row
from wgshade.figures.titles import MODE_TITLES
from wgshade.figures.tools import (
    compare,
    orbit,
    plot_albedo,
    plot_curves,
    plot_energy,
    plot_fresnel,
    plot_profile,
    profile,
    variants,
    write_animation,
)
from wgshade.formats.images import encode_image, write_bytes_atomically
from wgshade.formats.rayfile import load_scene
from wgshade.formats.rayshade.language import Tessellation
from wgshade.formats.rayshade.tokens import SceneFileWarning
from wgshade.geometry.refine import pn_triangles, split_t_junctions
from wgshade.renderer import Renderer
from wgshade.resources import packaged_file
from wgshade.scene.errors import InputError, SceneWarning
from wgshade.scene.lights import ATTENUATION_PRESETS, Light
from wgshade.scene.materials import BRASS
from wgshade.scene.objects import Mesh, Scene


@dataclass
class Figure:
    files: list[str]
    caption: str


def scene_file(name: str, tessellation: Tessellation | None = None) -> Scene:
    """A shipped scene; what it cannot render as written is said in the captions instead."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SceneFileWarning)
        return load_scene(str(packaged_file("scenes", name)), tessellation)


def _write_png(folder: str, name: str, image: np.ndarray) -> str:
    write_bytes_atomically(os.path.join(folder, name), encode_image(image, ".png"))
    return name


def _panel_figure(folder: str, name: str, panels: list[tuple[str, np.ndarray]],
                  caption: str) -> Figure:
    """A figure of one labelled row of (title, image) panels."""
    row = labelled_row([image for _, image in panels], [title for title, _ in panels])
    return Figure([_write_png(folder, name, row)], caption)


def _raster_and_traced(folder: str, name: str, scene_name: str, renderer: Renderer,
                       caption: str) -> Figure:
    """A shipped scene in raster Phong shading beside the trace mode."""
    scene = scene_file(scene_name)
    return _panel_figure(folder, name, [(MODE_TITLES[mode], renderer.render(scene, mode=mode))
                                        for mode in ("phong", "trace")], caption)


def _plot(folder: str, name: str, draw: object) -> list[str]:
    """Run a plotting call into folder/name; no file (and no failure) without matplotlib."""
    try:
        draw(os.path.join(folder, name))  # type: ignore[operator]
    except InputError as error:
        if "matplotlib" in str(error):
            return []
        raise
    return [name]


def p0_profile(scene: Scene, renderer: Renderer, samples: int = 60) -> dict[str, np.ndarray]:
    """Red-channel intensity from P0 to the middle of P1P2, in Gouraud and Phong shading."""
    p0, p1, p2 = scene.objects[0].mesh.vertices.astype(np.float64)
    fractions = np.linspace(0.02, 0.95, samples)
    pixels = np.floor(scene.camera.project(p0 + fractions[:, None] * ((p1 + p2) / 2 - p0)))
    columns, rows = pixels[:, 0].astype(int), pixels[:, 1].astype(int)
    return {mode: renderer.render(scene, mode=mode)[rows, columns, 0].astype(float)
            for mode in ("gouraud", "phong")}


def _plot_p0(path: str, scene: Scene, renderer: Renderer) -> None:
    from wgshade.figures.tools import pyplot, save_figure

    plt = pyplot()
    figure, axes = plt.subplots(figsize=(6, 3.2))
    values = p0_profile(scene, renderer)
    fractions = np.linspace(0.02, 0.95, len(values["gouraud"]))
    for mode, curve in values.items():
        axes.plot(fractions, curve, label=MODE_TITLES[mode])
    axes.set_xlabel("from P0 (0) to the middle of P1P2 (1)")
    axes.set_ylabel("red channel (0-255)")
    axes.legend()
    figure.tight_layout()
    save_figure(figure, path)
    plt.close(figure)


ORIENTATION_ANGLES = (0, 30, 60, 90)
interpolation_titles = {"scanline": "scan line", "perspective": "two triangles"}


def turn_in_picture(scene: Scene, degrees: float) -> Scene:
    """The scene turned by `degrees` in the picture: the camera rolled about its view axis."""
    right, up, _ = scene.camera.basis()
    angle = np.radians(degrees)
    rolled = np.cos(angle) * up + np.sin(angle) * right
    return replace(scene, camera=replace(scene.camera, up=tuple(rolled)))


def _figures(folder: str, renderer: Renderer) -> list[Figure]:
    figures = []
    four = scene_file("four_modes.ray")
    figures.append(Figure([_write_png(folder, "four_modes.png",
                                      compare(four, variants(), renderer))],
        "1. Polygon mesh shading: the same coarse sphere in wire frame, constant, Gouraud and "
        "Phong shading. Constant shading shows the facets; Gouraud smooths them but smears the "
        "highlight, and Mach bands show at facet edges."))

    p0 = scene_file("p0_triangle.ray")
    files = [_write_png(folder, "p0_triangle.png", compare(
        p0, [("Gouraud", {"mode": "gouraud"}), ("Phong", {"mode": "phong"})], renderer))]
    files += _plot(folder, "p0_profile.png", lambda path: _plot_p0(path, p0, renderer))
    figures.append(Figure(files,
        "2. The notes' triangle (v 0 0 0 / n 0 1 0 / v -1 0 1 / n 1 1 1 / v 1 0 1 / n 1 1 1, "
        "L = (-1, 1, 0), V = (1, 1, 0)): H = N only at P0. Gouraud interpolation averages the "
        "highlight out linearly with the other vertex intensities; Phong interpolation keeps "
        "it at P0. The plot is the red channel from P0 across the face."))

    panels = []
    for polygons in ("792", "344"):
        for normals, title in (("averaged", "Phong normal interpolation"),
                               ("surface", "normals from the implicit surface")):
            scene = scene_file(f"sphere_{polygons}_{normals}.ray")
            count = 36 * 22 if polygons == "792" else 26 * 13
            panels.append((f"{title}, {count} polygons", renderer.render(scene)))
    figures.append(_panel_figure(folder, "spheres.png", panels,
        "3. More on Phong shading: normals averaged from the faces against normals calculated "
        "directly from the implicit surface, at 792 polygons (36 x 22) and at 338 (26 x 13, "
        "the longitude-latitude grid nearest the notes' 344). More accurate normals are "
        "better than more polygons."))

    brass = scene_file("brass.ray")
    parameters = "; ".join(
        f"{obj.material.name}: specular {' '.join(f'{v:g}' for v in obj.material.specular)}, "
        f"specpow {obj.material.specpow:g}, reflect {obj.material.reflect:g}"
        for obj in brass.objects)
    figures.append(Figure([_write_png(folder, "brass.png", renderer.render(brass)),
                           _write_png(folder, "brass_physical.png",
                                      renderer.render(brass, model="physical"))],
        "4. The five brass surfaces, left to right (ambient 0.17 0.10 0.01, diffuse 0.45 0.29 "
        f"0.04 in all): {parameters}. reflect shows in the traced figure 12. Below, the same "
        "in the physical model: the yellow highlights are a metal whose Fresnel reflectance "
        "at normal incidence is the specular colour (no diffuse term), the white ones a "
        "lacquered brass (index 1.5), each as rough as its specpow matches."))

    floor = scene_file("attenuation.ray")
    rows = []
    heights = (1.0, 2.0, 4.0)
    for preset in ("inverse-square", "soft", "inverse"):
        images = []
        for height in heights:
            light = replace(floor.lights[0], attenuation=ATTENUATION_PRESETS[preset],
                            position=(0.0, 0.0, height))
            images.append(renderer.render(replace(floor, lights=[light]), size=(240, 180)))
        rows.append(labelled_row(images, [f"{preset}, light at height {h:g}" for h in heights]))
    figures.append(Figure([_write_png(folder, "attenuation.png", np.concatenate(rows))],
        "5. Light source attenuation, fatt = min(1/(c1 + c2 d + c3 d^2), 1): rows 1/d^2 "
        "(c3 = 1), c1 = c2 = 0.25, c3 = 0.5, and 1/d (c2 = 1); the light above the floor at "
        "three heights. The square law dims too fast near the light and too little far away."))

    fine = scene_file("four_modes.ray", Tessellation(sphere_subdivisions=5))
    specular = [(f"{s_title}, {p_title}", {"mode": "phong", **s_options, **p_options})
                for s_title, s_options in (("Phong (R.V)^n", {"specular": "phong"}),
                                           ("Blinn (N.H)^n", {"specular": "blinn"}))
                for p_title, p_options in (("cos^n", {"power": "exact"}),
                                           ("cos/(n-n cos+cos)", {"power": "approx"}))]
    figures.append(Figure([_write_png(folder, "specular.png",
                                      compare(fine, specular, renderer))],
        "6. The specular term: (R.V)^n against (N.H)^n (alpha is not beta, so the highlights "
        "differ), each with the exact power and with the notes' cheap stand-in."))

    strips, files = [], []
    for what in ("light", "eye"):
        frames = list(renderer.frames(orbit(fine, 24, what), size=(160, 160)))
        name = f"moving_{what}.gif"
        write_animation(os.path.join(folder, name), frames, fps=12.0)
        files.append(name)
        strips.append(labelled_row(frames[::6], [f"{what} moved {k * 90} degrees"
                                                 for k in range(4)]))
    files.insert(0, _write_png(folder, "moving.png", np.concatenate(strips)))
    figures.append(Figure(files,
        "7. Effect of moving the light source (top) and of moving the eye (bottom): the "
        "highlight follows both, the diffuse shading only the light. Animations beside."))

    lights = scene_file("several_lights.ray")
    figures.append(Figure([_write_png(folder, "normalise.png",
                                      compare(lights, variants("normalise"), renderer))],
        "8. Multiple light sources overexposing a white sphere: saturating each channel "
        "bleaches the highlights; clamping each light at 1/m keeps the sum in range but dims "
        "all; dividing by the largest channel keeps hue and saturation at the expense of value; "
        "dividing the picture by its peak keeps relative brightness."))

    slanted = scene_file("slanted_quad.ray")
    perspective_and_screen = [panel for panel in variants("interpolation", ["gouraud", "phong"])
                              if panel[1]["interpolation"] != "scanline"]
    figures.append(Figure([_write_png(folder, "interpolation.png", compare(
        slanted, perspective_and_screen, renderer))],
        "9. Perspective distortion (problem 3): a receding floor, interpolated "
        "perspective-correctly and in screen space, where the near end's values spread too far."))

    quad = scene_file("orientation.ray")
    turned = []
    for angle in ORIENTATION_ANGLES:
        for interpolation in ("scanline", "perspective"):
            turned.append((f"{angle} degrees, {interpolation_titles[interpolation]}",
                           renderer.render(turn_in_picture(quad, angle),
                                           interpolation=interpolation)))
    figures.append(_panel_figure(folder, "orientation.png", turned,
        "10. Orientation dependence (problem 4): one Gouraud-shaded quad, turned in the "
        "picture. Interpolated by the scan-line algorithm (along edges, then along each scan "
        "line) its shading changes as it turns; split into two triangles it keeps its shading "
        "but shows the diagonal."))

    row = four.camera.height // 2
    files = _plot(folder, "mach_bands.png", lambda path: plot_profile(
        profile(four, row, ["flat", "gouraud", "phong"], renderer), row, path))
    files += _plot(folder, "curves.png", plot_curves)
    figures.append(Figure(files,
        "11. Mach bands: intensity along the middle scan line of figure 1. Constant shading "
        "steps at each facet; Gouraud is piecewise linear, and the eye exaggerates its kinks. "
        "Below, cos(t)^n beside cos/(n - n cos + cos) for n = 1, 2, 8, 64."
        + ("" if files else " (Plots need matplotlib: pip install 'wgshade[plots]'.)")))

    figures.append(_raster_and_traced(folder, "brass_traced.png", "brass_floor.ray", renderer,
        "12. What the local model cannot show (the notes' lighting effects): the five brass "
        "surfaces on a light floor, raster Phong shading beside the trace mode, which casts a "
        "shadow ray to the light and follows each mirrored ray (reflect 0.1, 0.4, 0.1, 0, 0: "
        "the second sphere shows the floor and its neighbours most)."))

    figures.append(_raster_and_traced(folder, "glass.png", "glass_spheres.ray", renderer,
        "13. Refraction: a glass sphere (index 1.5) and a tinted one (index 1.3, body colour, "
        "extinction) before an opaque ball. Traced, the floor shows through the glass upside "
        "down, total internal reflection lights its rim, and light passing through the tinted "
        "sphere casts a coloured shadow; the raster modes draw their local colours alone."))
    figures.append(_physical_figure(folder, renderer))
    figures.append(_raster_and_traced(folder, "fresnel_spheres.png", "fresnel_spheres.ray",
                                      renderer,
        "16. Fresnel in the trace mode (the physical model): a glass sphere reflects and "
        "transmits the shares Fresnel gives, most reflected at its rim; the metal's mirror "
        "image is coloured by its complex index; the floor mirrors little seen from above and "
        "more towards grazing angles. The raster modes draw the local model alone."))
    figures.append(Figure(_plot(folder, "fresnel.png", plot_fresnel) +
                          _plot(folder, "albedo.png",
                                lambda path: plot_albedo(path, device=renderer.device)),
        "17. The notes' physics: Fresnel's reflected share Fr (and Ft = 1 - Fr) against the "
        "angle of incidence, for glass (index 1.5) and a metal (complex index per channel), "
        "the exact equation beside Schlick's approximation; and the directional albedo of the "
        "physical model, integrated over the hemisphere on the device: no curve rises above "
        "1, the white furnace test (a white plastic keeps most light; a rough metal loses "
        "some to its facets' shadowing)."))
    averaged = scene_file("staircase.ray")
    creased = load_scene(str(packaged_file("scenes", "staircase.ray")), crease=60.0)
    figures.append(_panel_figure(folder, "staircase.png", [
        ("averaged normals, Gouraud", renderer.render(averaged)),
        ("averaged normals, Phong", renderer.render(averaged, mode="phong")),
        ("crease 60, Gouraud", renderer.render(creased))],
        "19. Interpolation problem 6, unrepresentative vertex normals: a staircase whose "
        "vertex normals, averaged across its sharp edges, all lean the same way, so that "
        "treads and risers shade alike and the steps vanish (8 levels apart against 31 for the "
        "faces' own normals); with a crease angle of 60 degrees the vertices split at the "
        "edges and the steps come back (--crease, which mesh files use too)."))
    figures.extend(_interpolation_remedies(folder, renderer))
    figures.append(_radiosity_figure(folder, renderer))
    figures.append(_raster_and_traced(folder, "csg.png", "csg.ray", renderer,
        "24. Rayshade's CSG (scenes/csg.ray): a cube intersected with a ball and less two rods, "
        "a box less a ball, and the lens two balls share. The trace mode finds each solid's "
        "surface by intervals along the ray, with its shadows and its image in the floor; the "
        "raster modes draw the union of the objects."))
    figures.append(_raster_and_traced(folder, "lantern.png", "lantern.ray", renderer,
        "25. Incoherent transmission (the notes' T_bd term, Rayshade's translucency): a paper "
        "lantern lit from within (scenes/lantern.ray). Its lamp's light comes through the "
        "shade, diffusely and as a transmitted highlight where the lamp is seen through it. "
        "Traced, a cross before the lamp shadows the shade and the shade keeps the lamp's "
        "light from the floor; the raster modes, casting no shadow rays, light the floor "
        "through it."))
    figures.append(Figure(_plot(folder, "energy.png",
                                lambda path: plot_energy(path, renderer=renderer)),
        "18. Energy and intensity (the notes' first slide): a point source's intensity, per "
        "unit solid angle, is the same at any distance; the energy falling on a unit area "
        "facing it goes as 1/d^2, as the rendered points of a white quad under an "
        "inverse-square light show."))
    return figures


def _refined(refine: Callable[[Mesh], Mesh]) -> Callable[[Scene], Scene]:
    return lambda scene: replace(scene, objects=[replace(obj, mesh=refine(obj.mesh))
                                                 for obj in scene.objects])


def _remedy_figure(folder: str, renderer: Renderer, scene_name: str, titles: tuple[str, str],
                   remedy: Callable[[Scene], Scene], caption: str) -> Figure:
    """A shipped scene's problem beside the scene remedied."""
    scene = scene_file(scene_name)
    return _panel_figure(folder, scene_name.replace(".ray", ".png"), [
        (titles[0], renderer.render(scene)), (titles[1], renderer.render(remedy(scene)))],
        caption)


def _interpolation_remedies(folder: str, renderer: Renderer) -> list[Figure]:
    """Problems 6 (the Moebius strip), 2 (silhouettes) and 5 (T-junctions), each beside its
    remedy."""
    moebius = str(packaged_file("scenes", "moebius.ray"))
    problems: list[tuple[str, tuple[str, str], Callable[[Scene], Scene], str]] = [
        ("moebius.ray", ("averaged normals, Gouraud", "crease 60, Gouraud"),
         lambda _: load_scene(moebius, crease=60.0),
         "20. Interpolation problem 6 again: a Moebius strip has one side, so where it closes "
         "on itself faces wound one way meet faces wound the other, and the averaged normals "
         "of the vertices there nearly cancel: a dark seam (44 levels below the faces beside "
         "it). A crease angle splits those vertices and the seam goes (scenes/moebius.ray, "
         "--crease 60)."),
        ("silhouette.ray", ("80 faces, Phong", "PN triangles, 8 segments"),
         _refined(lambda mesh: pn_triangles(mesh, 8)),
         "21. Interpolation problem 2, the silhouette edge: a coarse sphere shades round but "
         "its outline stays a polygon, up to 7 pixels off the true circle. Bending each face "
         "to its corners' normals (curved PN triangles, --pn-triangles 8) brings the outline "
         "within 0.7 pixels (scenes/silhouette.ray)."),
        ("t_junction.ray", ("T-junctions, Gouraud", "neighbours split"),
         _refined(lambda mesh: split_t_junctions(mesh, 0.01)),
         "22. Interpolation problem 5, shared vertices: beside each undivided square a square "
         "cut in two, whose middle vertex is a T-junction on the square's edge. Gouraud "
         "interpolates that edge from its ends on one side and through the lit vertex on the "
         "other: a crack in intensity (65 levels, top). Where the vertex is a little off the "
         "edge (bottom) the background shows through (150 pixels). Splitting the undivided "
         "square at the vertex, snapping it onto the edge, closes both "
         "(scenes/t_junction.ray, --split-t-junctions 0.01)."),
    ]
    return [_remedy_figure(folder, renderer, *problem) for problem in problems]


def _radiosity_figure(folder: str, renderer: Renderer) -> Figure:
    """The Cornell box lit by a point light where its lamp is (the local model, then rays),
    beside its radiosity solution."""
    box = scene_file("cornell_box.ray")
    lamp = Light.point((278.0, 540.0, 279.5), (0.87, 0.74, 0.565))
    lit = replace(box, lights=[lamp])
    # the tall block's five faces (the last objects) a mirror, for the hybrid
    mirrored = replace(box, objects=box.objects[:-5] + [
        replace(obj, material=replace(obj.material, reflect=0.7, specular=(0.9, 0.9, 0.9)))
        for obj in box.objects[-5:]])
    with warnings.catch_warnings():   # that the lamp's emit is not drawn: the caption says
        warnings.simplefilter("ignore", SceneWarning)
        local = [("ambient term, Gouraud", renderer.render(lit, radiosity=False)),
                 ("traced, direct light", renderer.render(lit, radiosity=False, mode="trace"))]
    return _panel_figure(folder, "cornell_box.png", local + [
        ("radiosity, Gouraud", renderer.render(box)),
        ("radiosity and rays", renderer.render(mirrored, mode="trace"))],
        "23. The notes' radiosity slides on the Cornell box (scenes/cornell_box.ray). Left, "
        "the local model under a point light where the lamp is: a constant ambient term "
        "stands in for all interreflection. Middle, the trace mode: exact shadows, and still "
        "no light but the lamp's direct light, so the ceiling and the shadows are black: "
        "'not colour bleeding!'. Right, radiosity: the lamp (emit) and the diffuse "
        "interreflection solved, progressive refinement with ray-cast form factors on the "
        "device; red and green bleed onto the white walls and blocks, and the ceiling and "
        "the shadows are lit by the room. Last, the hybrid: the same solution in the trace "
        "mode, the tall block made a mirror, which reflects the lit room.")


def _physical_figure(folder: str, renderer: Renderer) -> Figure:
    """The empirical model's brass beside the physical model, and a roughness sweep."""
    scene = scene_file("physical_brass.ray")
    empirical = replace(scene, objects=[replace(obj, material=replace(
        BRASS["cbrass"], ambient=obj.material.ambient)) for obj in scene.objects])
    panels = [("empirical (cbrass)", renderer.render(empirical)),
              ("physical: metal | plastic", renderer.render(scene, model="physical"))]
    for roughness in (0.1, 0.5):
        rough = replace(scene, objects=[replace(obj, material=replace(
            obj.material, roughness=roughness)) for obj in scene.objects])
        panels.append((f"physical, roughness {roughness:g}",
                       renderer.render(rough, model="physical")))
    return _panel_figure(folder, "physical.png", panels,
        "14. The physical model (--model physical): Cook-Torrance microfacets with Fresnel. "
        "The empirical brass sphere (left, both spheres) against a metal, whose reflection is "
        "coloured by its complex index and which has no diffuse term, and a plastic of the "
        "same colour, whose white highlight brightens towards grazing angles; then both at "
        "roughness 0.1 and 0.5.")

def write_demo(folder: str) -> str:
    """Render every figure into `folder` and return the path of its index.html."""
    os.makedirs(folder, exist_ok=True)
    items = []
    for figure in _figures(folder, Renderer()):
        images = "".join(f'<img src="{name}" alt="{html.escape(name)}">' for name in figure.files)
        items.append(f"<figure>{images}<figcaption>{html.escape(figure.caption)}"
                     "</figcaption></figure>")
    index = os.path.join(folder, "index.html")
    page = ("<!doctype html><meta charset=utf-8><title>wgshade demo</title>"
            "<style>body{font-family:sans-serif;max-width:1400px;margin:auto}"
            "img{max-width:100%;display:block;margin:.5em 0}figure{margin:2em 0}</style>"
            "<h1>wgshade: the notes' figures</h1>\n" + "\n".join(items) + "\n")
    write_bytes_atomically(index, page.encode())
    return index
