"""Framing a bare mesh: a camera that shows its bounding box filling the picture, from a named
view round the model's up axis, and the default key and fill lights. No GPU code lives here."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from wgshade.scene.camera import Camera
from wgshade.scene.errors import InputError
from wgshade.scene.lights import Light
from wgshade.scene.objects import Mesh, Object, Scene

AXES: dict[str, tuple[float, float, float]] = {
    "x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
    "-x": (-1.0, 0.0, 0.0), "-y": (0.0, -1.0, 0.0), "-z": (0.0, 0.0, -1.0),
}
# Where the eye stands, in the model's (right, up, front) axes, and which model axis is up in
# the picture (seen from above, the model's front is at the bottom of the picture).
VIEWS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "three-quarter": ((0.45, 0.35, 1.0), (0.0, 1.0, 0.0)),
    "front": ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0)),
    "back": ((0.0, 0.0, -1.0), (0.0, 1.0, 0.0)),
    "right": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    "left": ((-1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
    "top": ((0.0, 1.0, 0.0), (0.0, 0.0, -1.0)),
    "bottom": ((0.0, -1.0, 0.0), (0.0, 0.0, 1.0)),
    "iso": ((1.0, 1.0, 1.0), (0.0, 1.0, 0.0)),
}
DEFAULT_VIEW, DEFAULT_UP, DEFAULT_FOV = "three-quarter", "y", 40.0
MARGIN = 1.05  # the box's projection fills the picture but for this much room


def model_axes(up: str) -> np.ndarray:
    """Rows right, up, front of a model whose up axis is `up` (x, y, z, -x, -y, -z): right is
    +x (+y where up is along x), and the front is the side of right x up."""
    if up not in AXES:
        raise InputError(f"unknown up axis {up!r}; choose one of {', '.join(AXES)}")
    upward = np.array(AXES[up])
    right = np.array(AXES["y"] if upward[0] != 0.0 else AXES["x"])
    return np.array([right, upward, np.cross(right, upward)])


def picture_angles(width: int, height: int, fov: float) -> tuple[float, float]:
    """(horizontal, vertical) angles of a pinhole with square pixels whose narrower side
    spans `fov` degrees."""
    if not 0.0 < fov < 180.0:
        raise InputError(f"fov must be between 0 and 180 degrees, got {fov}")
    narrow = math.tan(math.radians(fov) / 2.0)
    aspect = width / height
    half_x, half_y = (narrow * aspect, narrow) if aspect >= 1.0 else (narrow, narrow / aspect)
    return (math.degrees(2.0 * math.atan(half_x)), math.degrees(2.0 * math.atan(half_y)))


def _apex(lateral: np.ndarray, depth: np.ndarray, tan: float) -> tuple[float, float]:
    """The apex (lateral, depth) of the narrowest wedge of half-angle atan(`tan`), opening
    along +depth, that holds every point: its two sides each touch a point. A point (s, z)
    lies inside while s - a <= tan (z - d) and a - s <= tan (z - d)."""
    upper = float(np.max(lateral - tan * depth))    # a - tan d, the side on +lateral
    lower = float(np.max(-lateral - tan * depth))   # -a - tan d, the side on -lateral
    return (upper - lower) / 2.0, -(upper + lower) / (2.0 * tan)


def _centred(lateral: np.ndarray, ahead: np.ndarray) -> float:
    """The lateral offset a of the eye that centres the points' projection (s - a) / ahead
    (ahead > 0: each point's depth in front of the eye): the largest and the smallest
    ratio opposite. Their sum falls as a grows, piecewise linearly: each step solves the
    pieces through the current guess, kept inside a bracket that halves where a step would
    leave it."""
    def imbalance(a: float) -> tuple[float, int, int]:
        ratios = (lateral - a) / ahead
        top, bottom = int(np.argmax(ratios)), int(np.argmin(ratios))
        return float(ratios[top] + ratios[bottom]), top, bottom

    low, high = float(lateral.min()), float(lateral.max())
    a = (low + high) / 2.0
    for _ in range(200):
        value, top, bottom = imbalance(a)
        if value == 0.0:
            break
        low, high = (a, high) if value > 0.0 else (low, a)
        # where the two pieces through a sum to 0
        step = (lateral[top] * ahead[bottom] + lateral[bottom] * ahead[top]) \
            / (ahead[top] + ahead[bottom])
        following = float(step) if low < step < high else (low + high) / 2.0
        if following == a or high - low <= 4.0 * np.spacing(max(abs(low), abs(high))):
            break
        a = following
    return a


def framing_camera(points: np.ndarray, width: int, height: int, view: str = DEFAULT_VIEW,
                   up: str = DEFAULT_UP, fov: float = DEFAULT_FOV) -> Camera:
    """The camera that looks at `points` (N, 3) from `view` and sees all of them, their
    projection centred and filling the picture's width or height, whichever it reaches first,
    but for the margin. The eye stands where the wedge of the binding side's angle touches
    the points on both sides; the other side is centred at that distance. The look point is
    on the line of sight, as deep as the middle of the points' bounding box."""
    if view not in VIEWS:
        raise InputError(f"unknown view {view!r}; choose one of {', '.join(VIEWS)}")
    axes = model_axes(up)
    towards_eye, picture_up = (np.array(v) @ axes for v in VIEWS[view])
    towards_eye /= np.linalg.norm(towards_eye)
    horizontal, vertical = picture_angles(width, height, fov)
    points = np.asarray(points, np.float64).reshape(-1, 3)
    low, high = points.min(axis=0), points.max(axis=0)
    middle = (low + high) / 2.0
    scale = max(float(np.linalg.norm(high - low)),
                1e-9 * max(float(np.abs(middle).max()), 1.0), 1e-12)
    # A provisional camera only for its basis; the eye and the look point follow.
    right, upward, forward = Camera(
        eye=tuple(middle + towards_eye * scale), look=tuple(middle), up=tuple(picture_up),
        fov=horizontal, vfov=vertical, width=width, height=height).basis()
    tan_x = math.tan(math.radians(horizontal) / 2.0) / MARGIN
    tan_y = math.tan(math.radians(vertical) / 2.0) / MARGIN
    # Offsets from the middle, far from the origin or not (no cancellation in the eye's).
    relative = points - middle
    across, above, depth = relative @ right, relative @ upward, relative @ forward
    # The further back of the two apexes binds. Only points on a line through the apex put
    # it on the nearest point: the eye then stands a little in front of it.
    eye_depth = min(_apex(across, depth, tan_x)[1], _apex(above, depth, tan_y)[1],
                    float(depth.min()) - 1e-3 * scale)
    ahead = depth - eye_depth
    eye = middle + right * _centred(across, ahead) + upward * _centred(above, ahead) \
        + forward * eye_depth
    return Camera(eye=tuple(eye), look=tuple(eye - forward * eye_depth),
                  up=tuple(picture_up), fov=horizontal, vfov=vertical, width=width,
                  height=height)


def orthographic_framing(camera: Camera, points: np.ndarray) -> Camera:
    """`camera` made orthographic, looking the same way from the same distance, its line of
    sight moved sideways to the middle of the points and its view height fitted to them
    (the same margin as the perspective framing)."""
    right, up, forward = camera.basis()
    relative = np.asarray(points, np.float64).reshape(-1, 3) - np.asarray(camera.look)
    across, above = relative @ right, relative @ up
    shift = right * (across.max() + across.min()) / 2.0 + up * (above.max() + above.min()) / 2.0
    width, height = float(np.ptp(across)), float(np.ptp(above))
    view_height = max(height, width * camera.height / camera.width, 1e-12) * MARGIN
    return replace(camera, eye=tuple(np.asarray(camera.eye) + shift),
                   look=tuple(np.asarray(camera.look) + shift), projection="orthographic",
                   view_height=view_height)


def default_lights(camera: Camera) -> list[Light]:
    """A white key light at infinity from the upper left behind the eye, and a dim point fill
    light from the lower right: the lights a bare mesh file is rendered with."""
    right, up, forward = camera.basis()
    key = -0.6 * right + 0.8 * up - 0.7 * forward
    distance = float(np.linalg.norm(np.subtract(camera.eye, camera.look)))
    fill = np.asarray(camera.look) + distance * (0.8 * right - 0.2 * up - 0.6 * forward)
    return [Light.directional(tuple(key), (0.8, 0.8, 0.8)),
            Light.point(tuple(fill), (0.35, 0.35, 0.35))]


Subject = Scene | Mesh | Object | Sequence[Mesh | Object]


def frame(subject: Subject, width: int | None = None, height: int | None = None, *,
          view: str = DEFAULT_VIEW, up: str = DEFAULT_UP, fov: float = DEFAULT_FOV,
          projection: str = "perspective") -> Scene:
    """A scene that shows `subject` whole: a Scene (its camera replaced, its lights kept, or
    the default lights where it has none), a Mesh, an Object or a list of them (in the
    default material). The picture is `width` x `height` (default: the scene's, or 512x512).
    With `projection` "orthographic" the framed camera's view height fits the subject.
    This is how the command line renders a bare mesh file."""
    if isinstance(subject, Scene):
        scene = subject
    else:
        items = [subject] if isinstance(subject, (Mesh, Object)) else list(subject)
        objects = []
        for item in items:
            if isinstance(item, Mesh):
                objects.append(Object(item))
            elif isinstance(item, Object):
                objects.append(item)
            else:
                raise InputError(f"frame() takes a Scene, Mesh or Object (or a list of them), "
                                 f"got {type(item).__name__}")
        scene = Scene(objects=objects)
    if not scene.objects:
        raise InputError("frame(): there is nothing to frame (no objects)")
    given = isinstance(subject, Scene)   # a Scene keeps its picture size unless told
    width = width if width is not None else (scene.camera.width if given else 512)
    height = height if height is not None else (scene.camera.height if given else 512)
    points = np.concatenate([obj.mesh.vertices for obj in scene.objects])
    camera = framing_camera(points, width, height, view, up, fov)
    if projection == "orthographic":
        camera = orthographic_framing(camera, points)
    elif projection != "perspective":
        raise InputError(f"unknown projection {projection!r}; choose perspective or "
                         "orthographic")
    return replace(scene, camera=camera, lights=scene.lights or default_lights(camera))
