"""Plain dataclasses that describe what to render. No GPU code lives here."""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

RGB = tuple[float, float, float]
Vec3 = tuple[float, float, float]

ShadingMode = Literal["wireframe", "flat", "gouraud", "phong", "trace"]
SpecularModel = Literal["phong", "blinn"]
PowerModel = Literal["exact", "approx", "table"]
Interpolation = Literal["perspective", "screen", "scanline"]
NormaliseMode = Literal["saturate", "clamp", "max", "frame", "sequence"]

SHADING_MODES: tuple[str, ...] = ("wireframe", "flat", "gouraud", "phong", "trace")
# The raster modes: the notes' four (the trace mode adds rays to Phong's surface).
RASTER_MODES: tuple[str, ...] = ("wireframe", "flat", "gouraud", "phong")
SPECULAR_MODELS: tuple[str, ...] = ("phong", "blinn")
POWER_MODELS: tuple[str, ...] = ("exact", "approx", "table")
# The empirical model of the notes' middle slides, or their first slides' physics: a
# microfacet (Cook-Torrance) surface, with the exact Fresnel equation or Schlick's.
ILLUMINATION_MODELS: tuple[str, ...] = ("empirical", "physical")
FRESNEL_MODELS: tuple[str, ...] = ("exact", "schlick")
# A surface given no index (1, air's) reflects, in the physical model, as glass and most
# plastics do.
PHYSICAL_DEFAULT_INDEX = 1.5
INTERPOLATIONS: tuple[str, ...] = ("perspective", "screen", "scanline")
NORMALISE_MODES: tuple[str, ...] = ("saturate", "clamp", "max", "frame", "sequence")

# The notes' three attenuation curves: (c1, c2, c3) in fatt = min(1/(c1 + c2 d + c3 d^2), 1).
ATTENUATION_PRESETS: dict[str, Vec3] = {
    "inverse-square": (0.0, 0.0, 1.0),
    "soft": (0.25, 0.25, 0.5),
    "inverse": (0.0, 1.0, 0.0),
    "none": (1.0, 0.0, 0.0),
}


class InputError(ValueError):
    """Bad input from the user: reported in one line, exit code 2."""


class SceneWarning(UserWarning):
    """A scene that renders, but likely not as meant (no light, a colour above 1, ...)."""


# Bare mesh files' crease angle (degrees) where they carry no normals: a cube or a cylinder
# from a file keeps its edges, while faces of a coarse sphere (the notes' 344 polygons meet at
# about 20 degrees, an icosahedron's at 42) still share their normals.
MESH_FILE_CREASE = 60.0

# Coordinates are 32-bit on the device: beyond this a squared distance would overflow.
MAX_COORDINATE = 1e18


def _vec3(value: object, what: str) -> Vec3:
    array = np.asarray(value, dtype=np.float64).reshape(-1)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise InputError(f"{what} must be three finite numbers, got {value!r}")
    if np.abs(array).max() > MAX_COORDINATE:
        raise InputError(f"{what} {tuple(array)} is too large (at most {MAX_COORDINATE:g})")
    return (float(array[0]), float(array[1]), float(array[2]))


@dataclass
class Material:
    """Per-channel reflection coefficients, as in the notes' brass surfaces.

    `ambient`, `diffuse` and `specular` are the products Ka*Ca, Kd*Cd and Ks*Cs of the notes.
    `reflect` weights what a mirrored ray sees, in the trace mode (the raster modes cast none).
    `texture` (H, W, 3 or 4; 8-bit, or 0 to 1), row 0 the image's top: the surface's colour
    over the mesh's uvs, which scales ambient and diffuse as vertex colours do.
    The defaults are Rayshade's default surface (its surfdef.c), the one default of wgshade:
    for objects of scene files with no surface, bare mesh files and the API alike.
    """

    ambient: RGB = (0.1, 0.1, 0.1)
    diffuse: RGB = (0.6, 0.6, 0.6)
    specular: RGB = (0.5, 0.5, 0.5)
    specpow: float = 12.0
    reflect: float = 0.0
    name: str = ""
    texture: np.ndarray | None = field(default=None, compare=False, repr=False)
    shadowed: bool = True   # False: Rayshade's surface `noshadow`, never in shadow
    # The trace mode's transmission, Rayshade's: the share `transp` of what lies behind seen
    # through the surface, tinted by `body`, bent by the index of refraction `index`, and
    # inside the solid scaled by `extinct` to the power of the distance travelled.
    transp: float = 0.0
    index: float = 1.0
    body: RGB = (1.0, 1.0, 1.0)
    extinct: float = 1.0
    # The physical model: Beckmann's rms slope of the microfacets, and for a metal its complex
    # index of refraction n + ik per channel (a conductor: no diffuse term, coloured Fresnel).
    roughness: float = 0.3
    conductor: tuple[RGB, RGB] | None = None
    # Radiosity: the radiance the surface emits, in pixel units (an emitter of 0.5 alone, seen
    # straight on, is 0.5); drawn with radiosity only.
    emit: RGB = (0.0, 0.0, 0.0)
    # Rayshade's translucency (`translu K R G B STEXP`), the notes' incoherent transmission: a
    # light behind the surface comes through it, K x (translucent x (-N.L) + body x
    # (-R.V)^stexp), in every mode.
    translucency: float = 0.0
    translucent: RGB = (0.0, 0.0, 0.0)
    stexp: float = 0.0

    def __post_init__(self) -> None:
        if self.texture is not None:
            self.texture = _texture_texels(self.texture, self.name or "material")
        self.ambient = _vec3(self.ambient, "material ambient")
        self.diffuse = _vec3(self.diffuse, "material diffuse")
        self.specular = _vec3(self.specular, "material specular")
        for name in ("ambient", "diffuse", "specular"):
            colour = getattr(self, name)
            if max(colour) > 1.0:
                warnings.warn(f"material {self.name + ' ' if self.name else ''}{name} "
                              f"{colour} has a value above 1: colours run from 0 to 1 "
                              "(divide 0-255 values by 255)", SceneWarning, stacklevel=3)
        if not math.isfinite(self.specpow) or self.specpow < 0:
            raise InputError(f"specpow must be a finite number >= 0, got {self.specpow!r}")
        self.body = _vec3(self.body, "material body")
        self.translucent = _vec3(self.translucent, "material translucent colour")
        self.emit = _vec3(self.emit, "material emit")
        if min(self.emit) < 0.0:
            raise InputError(f"emit must be 0 or more in each channel, got {self.emit}")
        for name in ("reflect", "transp", "extinct", "translucency", "stexp"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise InputError(f"{name} must be a finite number >= 0, got {value!r}")
        if not (math.isfinite(self.index) and self.index > 0.0):
            raise InputError(f"index must be a number above 0, got {self.index!r}")
        if not (math.isfinite(self.roughness) and 0.001 <= self.roughness <= 10.0):
            raise InputError(f"roughness must be 0.001 to 10, got {self.roughness!r}")
        if self.conductor is not None:
            n, k = (_vec3(part, "conductor index") for part in self.conductor)
            if min(n) <= 0.0 or min(k) < 0.0:
                raise InputError(f"a conductor needs n > 0 and k >= 0, got n {n} k {k}")
            self.conductor = (n, k)

    @property
    def translucent_light(self) -> tuple[RGB, RGB]:
        """What a light behind the surface brings through it: K x translucent, the diffuse
        transmission, and K x body, the transmitted highlight's colour."""
        k = self.translucency
        return (tuple(k * c for c in self.translucent),   # type: ignore[return-value]
                tuple(k * c for c in self.body))

    def complex_index(self) -> tuple[RGB, RGB]:
        """n and k per channel, as the physical model's Fresnel equation takes them."""
        if self.conductor is not None:
            return self.conductor
        index = PHYSICAL_DEFAULT_INDEX if self.index == 1.0 else self.index
        return (index, index, index), (0.0, 0.0, 0.0)


def _texture_texels(image: object, name: str) -> np.ndarray:
    """An image as (H, W, 4) 8-bit RGBA texels, the texture's upload format."""
    array = np.asarray(image)
    if array.ndim == 2:
        array = array[..., None]
    if array.ndim != 3 or array.shape[2] not in (1, 3, 4) or min(array.shape[:2]) < 1:
        raise InputError(f"{name}: a texture must be an (H, W, 3) or (H, W, 4) image, got "
                         f"{array.shape}")
    if not np.issubdtype(array.dtype, np.integer):
        if not np.all(np.isfinite(array)) or array.min() < 0.0 or array.max() > 1.0:
            raise InputError(f"{name}: texture values must run from 0 to 1 (or be 8-bit)")
        array = np.round(array * 255.0)
    rgb = np.broadcast_to(array[..., :3], array.shape[:2] + (3,)).astype(np.uint8)
    return np.ascontiguousarray(np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), 255,
                                                             np.uint8)], axis=2))


@dataclass
class Light:
    """A point light (`position`) or a light at infinity (`direction`, pointing towards the light).

    A spot light is a point light with `spot_direction` (unit, the way it shines): Rayshade's
    spot, whose light falls off as cos^spot_power of the angle off that axis, is 0 behind it,
    and with a `spot_cone` (inner, outer degrees) also fades smoothly from the inner angle to
    nothing at the outer. `shadows` False: Rayshade's `noshadow` (the light casts none).
    """

    colour: RGB = (1.0, 1.0, 1.0)
    position: Vec3 | None = None
    direction: Vec3 | None = None
    attenuation: Vec3 = (1.0, 0.0, 0.0)
    spot_direction: Vec3 | None = None
    spot_power: float = 1.0
    spot_cone: tuple[float, float] | None = None
    shadows: bool = True

    def __post_init__(self) -> None:
        if (self.position is None) == (self.direction is None):
            raise InputError("a light needs exactly one of position (point) or direction")
        self.colour = _vec3(self.colour, "light colour")
        self.attenuation = _vec3(self.attenuation, "light attenuation")
        if self.spot_direction is not None:
            if self.position is None:
                raise InputError("a spot light needs a position")
            axis = np.asarray(_vec3(self.spot_direction, "spot direction"))
            if np.linalg.norm(axis) == 0.0:
                raise InputError("a spot light's target must differ from its position")
            self.spot_direction = _vec3(axis / np.linalg.norm(axis), "spot direction")
            if not (math.isfinite(self.spot_power) and self.spot_power >= 0.0):
                raise InputError(f"a spot light's power must be a number >= 0, got "
                                 f"{self.spot_power!r}")
            if self.spot_cone is not None:
                inner, outer = (float(angle) for angle in self.spot_cone)
                if not 0.0 <= inner <= outer <= 180.0:
                    raise InputError(f"a spot light's cone needs 0 <= inner <= outer <= 180 "
                                     f"degrees, got {inner:g} and {outer:g}")
                self.spot_cone = (inner, outer)
        if self.position is not None:
            self.position = _vec3(self.position, "light position")
        if self.direction is not None:
            direction = np.asarray(_vec3(self.direction, "light direction"))
            length = float(np.linalg.norm(direction))
            if length == 0.0:
                raise InputError("a directional light needs a non-zero direction")
            self.direction = _vec3(direction / length, "light direction")

    @classmethod
    def point(cls, position: Vec3, colour: RGB = (1.0, 1.0, 1.0),
              attenuation: Vec3 | str = (1.0, 0.0, 0.0)) -> Light:
        if isinstance(attenuation, str):
            if attenuation not in ATTENUATION_PRESETS:
                raise InputError(f"unknown attenuation preset {attenuation!r}; "
                                 f"choose one of {', '.join(ATTENUATION_PRESETS)}")
            attenuation = ATTENUATION_PRESETS[attenuation]
        return cls(colour=colour, position=position, attenuation=attenuation)

    @classmethod
    def directional(cls, direction: Vec3, colour: RGB = (1.0, 1.0, 1.0)) -> Light:
        return cls(colour=colour, direction=direction)

    @classmethod
    def spot(cls, position: Vec3, target: Vec3, colour: RGB = (1.0, 1.0, 1.0),
             power: float = 1.0, cone: tuple[float, float] | None = None,
             attenuation: Vec3 | str = (1.0, 0.0, 0.0)) -> Light:
        """Rayshade's `light I spot POSITION TARGET power [inner outer]`."""
        light = cls.point(position, colour, attenuation)
        return replace(light, spot_direction=tuple(np.subtract(target, position)),
                       spot_power=power, spot_cone=cone)

    @property
    def is_point(self) -> bool:
        return self.position is not None


PROJECTIONS: tuple[str, ...] = ("perspective", "orthographic")
# A camera pose's axes: OpenCV's (x right, y down, z forward, the way the camera looks) or
# OpenGL's (x right, y up, z backward).
POSE_CONVENTIONS: tuple[str, ...] = ("opencv", "opengl")
POSE_KINDS: tuple[str, ...] = ("camera_to_world", "world_to_camera")


@dataclass
class Camera:
    """Rayshade's camera: eye point, look point, up vector and the full horizontal field of view.

    With no `vfov`, the vertical angle is fov * height / width degrees (Rayshade's linear rule).
    Image right is view direction x up; image row 0 is the top of the picture.

    `principal` (cx, cy): the principal point in pixels, OpenCV's convention (pixel (i, j)'s
    centre at (i, j)); None puts it at the picture's centre, ((W - 1) / 2, (H - 1) / 2).
    `Camera.from_intrinsics` makes one from fx, fy, cx, cy and a pose.
    `projection` "orthographic": parallel rays along the view direction through a picture
    `view_height` scene units high (None: the height the vertical fov spans at the look
    point), centred on the eye's line of sight; the fov then only sets that default.
    """

    eye: Vec3 = (0.0, -10.0, 0.0)
    look: Vec3 = (0.0, 0.0, 0.0)
    up: Vec3 = (0.0, 0.0, 1.0)
    fov: float = 45.0
    vfov: float | None = None
    width: int = 512
    height: int = 512
    projection: str = "perspective"
    view_height: float | None = None
    principal: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        self.eye = _vec3(self.eye, "camera eye")
        self.look = _vec3(self.look, "camera look point")
        self.up = _vec3(self.up, "camera up")
        check_size(self.width, self.height)
        if not 0.0 < self.fov < 180.0:
            raise InputError(f"fov must be between 0 and 180 degrees, got {self.fov}")
        if self.vfov is not None and not 0.0 < self.vfov < 180.0:
            raise InputError(f"vertical fov must be between 0 and 180 degrees, got {self.vfov}")
        if not 0.0 < self.vertical_fov < 180.0:
            raise InputError(f"the vertical field of view, fov {self.fov:g} x height "
                             f"{self.height} / width {self.width} = {self.vertical_fov:g} "
                             "degrees (Rayshade's rule), is not below 180: give the vertical "
                             "angle too (fov H V)")
        forward = np.subtract(self.look, self.eye)
        if np.linalg.norm(forward) == 0.0:
            raise InputError("camera eye and look point coincide")
        if np.linalg.norm(np.cross(forward, self.up)) < 1e-12 * np.linalg.norm(forward):
            raise InputError("camera up vector is parallel to the view direction")
        if self.projection not in PROJECTIONS:
            raise InputError(f"unknown projection {self.projection!r}; choose one of "
                             f"{', '.join(PROJECTIONS)}")
        if self.view_height is not None and not (math.isfinite(self.view_height)
                                                 and self.view_height > 0.0):
            raise InputError(f"the view height must be a number above 0, got {self.view_height}")
        if self.principal is not None:
            principal = np.asarray(self.principal, np.float64).reshape(-1)
            if principal.shape != (2,) or not np.all(np.isfinite(principal)):
                raise InputError(f"the principal point must be two finite numbers (cx, cy), "
                                 f"got {self.principal!r}")
            self.principal = (float(principal[0]), float(principal[1]))

    @classmethod
    def from_intrinsics(cls, fx: float, fy: float, cx: float, cy: float, width: int,
                        height: int, pose: object, kind: str = "camera_to_world",
                        convention: str = "opencv") -> Camera:
        """A pinhole camera from its intrinsics (focal lengths and principal point in pixels,
        OpenCV's convention: pixel (i, j)'s centre at (i, j)) and a 4x4 rigid `pose`, either
        camera-to-world or world-to-camera (`kind`), in OpenCV's axes (x right, y down, z
        forward) or OpenGL's (x right, y up, z backward)."""
        if kind not in POSE_KINDS:
            raise InputError(f"unknown pose kind {kind!r}; choose one of {', '.join(POSE_KINDS)}")
        if convention not in POSE_CONVENTIONS:
            raise InputError(f"unknown pose convention {convention!r}; choose one of "
                             f"{', '.join(POSE_CONVENTIONS)}")
        values = (fx, fy, cx, cy)
        if not all(isinstance(v, (int, float, np.number)) and math.isfinite(v) for v in values):
            raise InputError(f"intrinsics must be finite numbers, got fx={fx!r}, fy={fy!r}, "
                             f"cx={cx!r}, cy={cy!r}")
        if fx <= 0.0 or fy <= 0.0:
            raise InputError(f"focal lengths must be above 0, got fx={fx}, fy={fy}")
        matrix = np.asarray(pose, np.float64)
        if matrix.shape != (4, 4) or not np.all(np.isfinite(matrix)):
            raise InputError(f"a camera pose must be a 4x4 matrix of finite numbers, got "
                             f"shape {matrix.shape}")
        if not np.allclose(matrix[3], (0.0, 0.0, 0.0, 1.0)):
            raise InputError("a camera pose's last row must be 0 0 0 1")
        rotation = matrix[:3, :3]
        if not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-6) \
                or np.linalg.det(rotation) <= 0.0:
            raise InputError("a camera pose's 3x3 part must be a rotation (orthonormal, "
                             "determinant +1): no scale, shear or mirror")
        if kind == "world_to_camera":
            rotation, centre = rotation.T, -rotation.T @ matrix[:3, 3]
        else:
            centre = matrix[:3, 3]
        right, second, third = rotation.T
        forward, up = (third, -second) if convention == "opencv" else (-third, second)
        check_size(width, height)
        return cls(eye=tuple(centre), look=tuple(centre + forward), up=tuple(up),
                   fov=math.degrees(2.0 * math.atan(width / (2.0 * fx))),
                   vfov=math.degrees(2.0 * math.atan(height / (2.0 * fy))),
                   width=width, height=height, principal=(float(cx), float(cy)))

    @property
    def vertical_fov(self) -> float:
        return self.vfov if self.vfov is not None else self.fov * self.height / self.width

    @property
    def orthographic(self) -> bool:
        return self.projection == "orthographic"

    @property
    def intrinsics(self) -> np.ndarray:
        """The perspective camera's 3x3 matrix K (OpenCV's convention for cx, cy)."""
        cx, cy = self._principal()
        return np.array([[self.width / 2.0 / math.tan(math.radians(self.fov) / 2.0), 0.0, cx],
                         [0.0, self.height / 2.0 / math.tan(math.radians(self.vertical_fov)
                                                            / 2.0), cy],
                         [0.0, 0.0, 1.0]])

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit (right, up, forward) vectors of the view, in world space. (In plain floats:
        numpy's cross product of two 3-vectors costs tens of microseconds, several times a
        frame.)"""
        fx, fy, fz = (look - eye for look, eye in zip(self.look, self.eye))
        length = math.sqrt(fx * fx + fy * fy + fz * fz)
        fx, fy, fz = fx / length, fy / length, fz / length
        ux, uy, uz = self.up
        rx, ry, rz = fy * uz - fz * uy, fz * ux - fx * uz, fx * uy - fy * ux
        length = math.sqrt(rx * rx + ry * ry + rz * rz)
        rx, ry, rz = rx / length, ry / length, rz / length
        return (np.array((rx, ry, rz)), np.array((ry * fz - rz * fy, rz * fx - rx * fz,
                                                  rx * fy - ry * fx)), np.array((fx, fy, fz)))

    def with_size(self, width: int, height: int) -> Camera:
        return replace(self, width=width, height=height)

    def _principal(self) -> tuple[float, float]:
        if self.principal is None:
            return (self.width - 1) / 2.0, (self.height - 1) / 2.0
        return self.principal

    def _principal_shift(self) -> tuple[float, float]:
        """Where the view's axis meets the picture, in normalised device coordinates."""
        cx, cy = self._principal()
        return 2.0 * (cx + 0.5) / self.width - 1.0, 1.0 - 2.0 * (cy + 0.5) / self.height

    def half_extent(self) -> tuple[float, float]:
        """Orthographic: half the picture's width and height in scene units."""
        height = self.view_height
        if height is None:
            distance = float(np.linalg.norm(np.subtract(self.look, self.eye)))
            height = 2.0 * distance * math.tan(math.radians(self.vertical_fov) / 2.0)
        return height / 2.0 * self.width / self.height, height / 2.0

    def towards_viewer(self) -> np.ndarray:
        """(x, y, z, w): the eye as a point (w = 1), or for an orthographic camera the unit
        direction towards the viewer at infinity (w = 0); a plane (n, d) faces it where
        n.xyz + d w > 0."""
        if self.orthographic:
            return np.append(-self.basis()[2], 0.0)
        return np.append(np.asarray(self.eye, np.float64), 1.0)

    def view_projection(self, near: float,
                        window: tuple[int, int, int, int] | None = None,
                        far: float | None = None) -> np.ndarray:
        """World -> clip matrix (4x4, acts on column vectors) with reversed depth.

        Perspective: infinite, depth near / distance (1 on the near plane, 0 at infinity).
        Orthographic: depth (far - distance) / (far - near), distance along the view axis
        from the eye's plane (it may be negative: nothing behind the eye is cut off).
        `window` = (x, y, w, h) in pixels of the full image selects a tile: the tile's pixels
        are the image's pixels.
        """
        right, up, forward = self.basis()
        eye = np.asarray(self.eye)
        shift_x, shift_y = self._principal_shift()
        if self.orthographic:
            if far is None:
                raise ValueError("an orthographic projection needs its far plane")
            half_x, half_y = self.half_extent()
            span = far - near
            view_proj = np.array([
                [*(right / half_x), -right @ eye / half_x + shift_x],
                [*(up / half_y), -up @ eye / half_y + shift_y],
                [*(-forward / span), (far + forward @ eye) / span],
                [0.0, 0.0, 0.0, 1.0],
            ])
        else:
            sx = 1.0 / math.tan(math.radians(self.fov) / 2.0)
            sy = 1.0 / math.tan(math.radians(self.vertical_fov) / 2.0)
            view_proj = np.array([
                [*(sx * right + shift_x * forward), -(sx * right + shift_x * forward) @ eye],
                [*(sy * up + shift_y * forward), -(sy * up + shift_y * forward) @ eye],
                [0.0, 0.0, 0.0, near],
                [*forward, -forward @ eye],
            ])
        if window is not None:
            x, y, w, h = window
            width, height = self.width, self.height
            tile = np.array([
                [width / w, 0.0, 0.0, (width - 2.0 * x) / w - 1.0],
                [0.0, height / h, 0.0, 1.0 - height / h + 2.0 * y / h],
                [0.0, 0.0, 1.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
            ])
            view_proj = tile @ view_proj
        return view_proj

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates (x right, y down; a pixel's centre at +0.5) of world points (N, 3)."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        clip = np.concatenate([points, np.ones((len(points), 1))], axis=1) @ \
            self.view_projection(1.0, far=2.0).T
        ndc = clip[:, :2] / clip[:, 3:]
        return np.stack([(ndc[:, 0] + 1.0) / 2.0 * self.width,
                         (1.0 - ndc[:, 1]) / 2.0 * self.height], axis=1)

    def pixel_offsets(self) -> tuple[np.ndarray, np.ndarray]:
        """Each pixel centre's offset from the view axis along right (W,) and up (H,): in
        scene units (orthographic), or per unit of depth along the view axis (perspective)."""
        shift_x, shift_y = self._principal_shift()
        ndc_x = (np.arange(self.width) + 0.5) / self.width * 2.0 - 1.0 - shift_x
        ndc_y = 1.0 - (np.arange(self.height) + 0.5) / self.height * 2.0 - shift_y
        if self.orthographic:
            half_x, half_y = self.half_extent()
        else:
            half_x = math.tan(math.radians(self.fov) / 2.0)
            half_y = math.tan(math.radians(self.vertical_fov) / 2.0)
        return ndc_x * half_x, ndc_y * half_y

    def pixel_rays(self) -> tuple[np.ndarray, np.ndarray]:
        """(origin, unit direction) of the ray through each pixel centre: the eye and (H, W, 3)
        directions, or for an orthographic camera (H, W, 3) origins in the eye's plane and the
        view direction."""
        right, up, forward = self.basis()
        across, above = self.pixel_offsets()
        offsets = across[None, :, None] * right + above[:, None, None] * up
        if self.orthographic:
            origins = np.asarray(self.eye) + offsets
            return origins, np.broadcast_to(forward, origins.shape)
        directions = forward + offsets
        directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
        return np.asarray(self.eye), directions


# Radiosity's cuts of every patch into elements a user can choose (1: the patches themselves).
RADIOSITY_ELEMENT_CUTS = (1, 2, 4)


def check_radiosity(residual: float, elements: int | None) -> None:
    """A radiosity solve's residual (0 to 1) and elements a side (None: adaptive)."""
    if not (math.isfinite(residual) and 0.0 < residual < 1.0):
        raise InputError(f"radiosity residual must be between 0 and 1, got {residual!r}")
    if elements is not None and elements not in RADIOSITY_ELEMENT_CUTS:
        raise InputError(f"radiosity elements must be one of "
                         f"{', '.join(map(str, RADIOSITY_ELEMENT_CUTS))} a side, got "
                         f"{elements!r}")


MAX_IMAGE_SIDE = 32768
# The picture is returned as one (H, W, 4) uint8 array: at most 1 GiB of it.
MAX_IMAGE_PIXELS = 16384 * 16384


def check_size(width: int, height: int) -> None:
    if not (isinstance(width, (int, np.integer)) and isinstance(height, (int, np.integer))):
        raise InputError(f"image size must be whole numbers, got {width}x{height}")
    if width < 1 or height < 1:
        raise InputError(f"image size must be at least 1x1, got {width}x{height}")
    if width > MAX_IMAGE_SIDE or height > MAX_IMAGE_SIDE or width * height > MAX_IMAGE_PIXELS:
        raise InputError(f"image size {width}x{height} is too large (at most "
                         f"{MAX_IMAGE_SIDE} pixels a side and {MAX_IMAGE_PIXELS} in all)")


@dataclass
class Mesh:
    """A triangle mesh: world-space vertices (V, 3), faces (F, 3) and optional vertex normals.

    Planar polygons are kept as such: `face_polygon` (F,) gives the polygon each triangle
    belongs to (a fan of consecutive faces; None: every triangle is its own polygon). Flat
    shading lights a polygon once, the wire frame draws its own edges, and scan-line
    interpolation runs over quads whole. `quads` (Q, 4) builds such a mesh from quads.
    A face with vertex normals is wound to agree with them (see `orient_by_normals`).

    Without normals, each vertex gets the notes' average of the unit normals of the faces
    round its point (corners at the same position are one point, as STL files store them).
    `crease` (degrees) keeps that average from crossing edges where faces meet at a sharper
    angle: the mesh's vertices are split there, and it carries the normals from then on.
    `colours` (V, 3): each vertex's own colour (0 to 1, or 8-bit), which scales the
    material's ambient and diffuse colours there, interpolated as the mode interpolates.
    `uvs` (V, 2): each vertex's texture coordinates for the material's `texture` (OBJ's
    convention: (0, 0) the image's bottom-left corner, repeating beyond 0..1).
    `face_colours` (F, 3): each face's own colour in flat shading, in place of the mean of
    its polygon's vertex colours (how radiosity shows its elements); the other modes draw
    the vertex colours.
    Coordinates are kept in float64; the renderer uploads them relative to the scene.
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None = None
    name: str = ""
    quads: np.ndarray | None = None
    face_polygon: np.ndarray | None = None
    crease: float | None = None
    colours: np.ndarray | None = None
    uvs: np.ndarray | None = None
    face_colours: np.ndarray | None = None

    def __post_init__(self) -> None:
        from wgshade.geometry import (checked_colours, checked_uvs, creased_normals,
                                      orient_by_normals, validate_mesh)

        if self.quads is not None:
            self.quads = np.ascontiguousarray(self.quads, dtype=np.int64).reshape(-1, 4)
            self.faces = self.quads[:, [0, 1, 2, 0, 2, 3]].reshape(-1, 3)
            self.face_polygon = np.repeat(np.arange(len(self.quads)), 2)
        if self.face_polygon is not None:
            self.face_polygon = np.asarray(self.face_polygon, dtype=np.int64).reshape(-1)
            if len(self.face_polygon) != len(np.asarray(self.faces).reshape(-1, 3)):
                raise InputError(f"{self.name or 'mesh'}: face_polygon needs one polygon "
                                 "index per face")
        name = self.name or "mesh"
        vertex_count = len(np.asarray(self.vertices).reshape(-1, 3))
        if self.colours is not None:
            self.colours = checked_colours(self.colours, vertex_count, name)
        if self.uvs is not None:
            self.uvs = checked_uvs(self.uvs, vertex_count, name)
        if self.face_colours is not None:
            self.face_colours = checked_colours(self.face_colours,
                                                len(np.asarray(self.faces).reshape(-1, 3)),
                                                name, "face")
        self.vertices, self.faces, self.normals, kept, kept_vertices = validate_mesh(
            self.vertices, self.faces, self.normals, name)
        if kept_vertices is not None:
            self._keep_vertices(kept_vertices)
        if self.face_polygon is not None and kept is not None:
            self.face_polygon = self.face_polygon[kept]
        if self.face_colours is not None and kept is not None:
            self.face_colours = self.face_colours[kept]
        if self.quads is not None and len(self.faces) != 2 * len(self.quads):
            self.quads = None  # a degenerate half was dropped: no longer a mesh of quads
        if self.crease is not None:
            if not (math.isfinite(self.crease) and 0.0 <= self.crease <= 180.0):
                raise InputError(f"{self.name or 'mesh'}: crease must be an angle of 0 to 180 "
                                 f"degrees, got {self.crease!r}")
            if self.normals is None:
                self.vertices, self.faces, self.normals, source = creased_normals(
                    self.vertices, self.faces, self.crease)
                self._keep_vertices(source)
                self.quads = None  # its corners were numbered before the split
        if self.normals is not None:
            self.faces = orient_by_normals(self.vertices, self.faces, self.normals)

    def _keep_vertices(self, source: np.ndarray) -> None:
        """The per-vertex data that rides with the vertices, for vertices taken from `source`."""
        if self.colours is not None:
            self.colours = self.colours[source]
        if self.uvs is not None:
            self.uvs = self.uvs[source]

    @functools.cached_property
    def point_ids(self) -> np.ndarray:
        """Each vertex's point (geometry.position_ids): found once, for the normals, the
        closedness test and the wire frame's edges alike."""
        from wgshade.geometry import position_ids

        return position_ids(self.vertices)

    @classmethod
    def from_polygons(cls, vertices: np.ndarray, polygons: list[list[int]],
                      normals: np.ndarray | None = None, name: str = "",
                      colours: np.ndarray | None = None, uvs: np.ndarray | None = None
                      ) -> Mesh:
        """A mesh of planar polygons (each a list of at least 3 vertex indices), each cut
        into a fan of triangles from its first corner."""
        faces, owner = [], []
        for index, corners in enumerate(polygons):
            if len(corners) < 3:
                raise InputError(f"{name or 'mesh'}: polygon {index} has fewer than 3 corners")
            for k in range(1, len(corners) - 1):
                faces.append((corners[0], corners[k], corners[k + 1]))
                owner.append(index)
        return cls(vertices, np.array(faces, dtype=np.int64).reshape(-1, 3), normals, name,
                   face_polygon=np.array(owner, dtype=np.int64), colours=colours, uvs=uvs)

    def with_normals(self, normals: np.ndarray | None, crease: float | None = None) -> Mesh:
        """The same faces with other normals: given, or (None) averaged, within `crease`."""
        return Mesh(self.vertices, self.faces, normals, self.name,
                    face_polygon=self.face_polygon, crease=crease, colours=self.colours,
                    uvs=self.uvs, face_colours=self.face_colours)

    @classmethod
    def from_trimesh(cls, mesh: object, name: str = "") -> Mesh:
        from wgshade.geometry import mesh_from_trimesh

        return mesh_from_trimesh(mesh, name)

    @classmethod
    def from_file(cls, path: str, crease: float | None = MESH_FILE_CREASE) -> Mesh:
        """A mesh file (all its parts in one mesh). Where the file has no normals they are
        averaged within `crease` degrees: a bare file's cube keeps its edges, a sphere stays
        smooth (None: averaged across every edge, as the notes do)."""
        from wgshade.geometry import load_mesh_file

        return load_mesh_file(path, crease)


@dataclass
class Object:
    """A mesh with its material. `cull` drops back faces; None means: when the mesh is closed."""

    mesh: Mesh
    material: Material = field(default_factory=Material)
    cull: bool | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.mesh, Mesh):
            kind = type(self.mesh).__name__
            hint = " (convert it with wgshade.Mesh.from_trimesh(mesh))" \
                if type(self.mesh).__module__.startswith("trimesh") else ""
            raise InputError(f"Object needs a wgshade.Mesh, got a {kind}{hint}")
        if not isinstance(self.material, Material):
            raise InputError(f"Object's material must be a wgshade.Material, got a "
                             f"{type(self.material).__name__}")


@dataclass
class RenderOptions:
    """How to shade: every choice the notes offer, with the defaults a user expects."""

    mode: ShadingMode = "phong"
    specular: SpecularModel = "phong"
    power: PowerModel = "exact"
    model: str = "empirical"
    fresnel: str = "exact"
    viewer: Literal["local", "infinite"] = "local"
    interpolation: Interpolation = "perspective"
    normalise: NormaliseMode = "saturate"
    gamma: float = 1.0
    all_edges: bool = False
    wire_colour: RGB = (1.0, 1.0, 1.0)
    line_width: float = 1.5
    # the trace mode: Rayshade's ray tree, at most `maxdepth` reflections deep, a ray spawned
    # only where its share of the pixel exceeds `cutoff` in some channel (its defaults)
    maxdepth: int = 5
    cutoff: RGB = (0.002, 0.002, 0.002)
    # samples x samples per pixel, averaged (Rayshade's -S / `sample N [jitter|nojitter]`):
    # stratified over the pixel, each jittered within its cell by a fixed seed, or centred
    samples: int = 1
    jitter: bool = True
    # Radiosity (wgshade/radiosity.py): diffuse interreflection solved for the scene, in
    # patches of about `patch_size` (None: 1/12 of the scene's diagonal), until the unshot
    # energy is under `residual` of what the emitters and lights put in. Each patch is cut
    # into 2 x 2 elements, and 4 x 4 where the solution bends, or into `elements` x
    # `elements` (RADIOSITY_ELEMENT_CUTS) everywhere.
    radiosity: bool = False
    patch_size: float | None = None
    residual: float = 1e-3
    elements: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.maxdepth, (int, np.integer)) or not 0 <= self.maxdepth <= 30:
            raise InputError(f"maxdepth must be a whole number from 0 to 30, got "
                             f"{self.maxdepth!r}")
        self.cutoff = _vec3(self.cutoff, "cutoff")
        if not isinstance(self.samples, (int, np.integer)) or not 1 <= self.samples <= 16:
            raise InputError(f"samples must be a whole number from 1 to 16, got "
                             f"{self.samples!r}")
        for value, allowed, what in (
            (self.mode, SHADING_MODES, "shading mode"),
            (self.specular, SPECULAR_MODELS, "specular model"),
            (self.power, POWER_MODELS, "power model"),
            (self.model, ILLUMINATION_MODELS, "illumination model"),
            (self.fresnel, FRESNEL_MODELS, "Fresnel model"),
            (self.viewer, ("local", "infinite"), "viewer"),
            (self.interpolation, INTERPOLATIONS, "interpolation"),
            (self.normalise, NORMALISE_MODES, "normalise mode"),
        ):
            if value not in allowed:
                raise InputError(f"unknown {what} {value!r}; choose one of {', '.join(allowed)}")
        if not (math.isfinite(self.gamma) and self.gamma > 0):
            raise InputError(f"gamma must be a finite number > 0, got {self.gamma!r}")
        if not (math.isfinite(self.line_width) and self.line_width > 0):
            raise InputError(f"line width must be > 0, got {self.line_width!r}")
        self.wire_colour = _vec3(self.wire_colour, "wire colour")
        if self.patch_size is not None and not (math.isfinite(self.patch_size)
                                                and self.patch_size > 0.0):
            raise InputError(f"patch size must be a number above 0, got {self.patch_size!r}")
        check_radiosity(self.residual, self.elements)
        if self.radiosity and self.mode == "wireframe":
            raise InputError("radiosity is shown in flat, gouraud, phong or trace shading, "
                             "not the wire frame")


CSG_OPERATIONS: tuple[str, ...] = ("union", "intersect", "difference")
# A solid's inside is a truth table over its objects' insides: 2^16 bits at most.
MAX_CSG_OBJECTS = 16


@dataclass(frozen=True)
class Csg:
    """Rayshade's constructive solid geometry of closed objects: the union, the intersection,
    or the difference (the first less all the others) of its operands, each an index into
    `scene.objects` or a nested Csg. The trace mode draws it exactly; the raster modes draw
    the union of its objects."""

    operation: Literal["union", "intersect", "difference"]
    operands: tuple[int | Csg, ...]

    def __post_init__(self) -> None:
        if self.operation not in CSG_OPERATIONS:
            raise InputError(f"unknown CSG operation {self.operation!r}; choose one of "
                             f"{', '.join(CSG_OPERATIONS)}")
        operands = tuple(self.operands)
        object.__setattr__(self, "operands", operands)
        if len(operands) < 2:
            raise InputError(f"CSG {self.operation} needs at least two operands, got "
                             f"{len(operands)}")
        for operand in operands:
            if not isinstance(operand, Csg) and not (
                    isinstance(operand, (int, np.integer)) and not isinstance(operand, bool)
                    and operand >= 0):
                raise InputError(f"a CSG operand is an object's index or a Csg, got "
                                 f"{operand!r}")

    def objects(self) -> list[int]:
        """The indices of its objects, in the order the truth table's bits take them."""
        return [index for operand in self.operands
                for index in (operand.objects() if isinstance(operand, Csg) else [operand])]

    def contains(self, inside: dict[int, bool]) -> bool:
        """Whether a point is in the solid, given whether it is in each of its objects."""
        within = [operand.contains(inside) if isinstance(operand, Csg) else inside[operand]
                  for operand in self.operands]
        if self.operation == "union":
            return any(within)
        if self.operation == "intersect":
            return all(within)
        return within[0] and not any(within[1:])

    def truth_table(self) -> np.ndarray:
        """Bit s of the table (uint32 words, least significant bit first) says whether the
        solid holds a point that is inside its i-th object where bit i of s is set."""
        objects = self.objects()
        states = 1 << len(objects)
        bits = np.array([self.contains({index: bool(state >> i & 1)
                                        for i, index in enumerate(objects)})
                         for state in range(states)], np.uint64)
        words = np.zeros(max(1, states // 32), np.uint64)
        np.add.at(words, np.arange(states) // 32,
                  bits << (np.arange(states, dtype=np.uint64) % np.uint64(32)))
        return words.astype(np.uint32)

    def renumbered(self, mapping: dict[int, int]) -> Csg:
        """The same solid over other indices: operand i becomes mapping[i]."""
        return Csg(self.operation, tuple(
            operand.renumbered(mapping) if isinstance(operand, Csg) else mapping[operand]
            for operand in self.operands))


@dataclass
class Scene:
    """Everything in one picture. `ambient` is the notes' Ia, the global ambient light."""

    objects: list[Object] = field(default_factory=list)
    lights: list[Light] = field(default_factory=list)
    camera: Camera = field(default_factory=Camera)
    ambient: RGB = (1.0, 1.0, 1.0)
    background: RGB = (0.0, 0.0, 0.0)
    options: RenderOptions = field(default_factory=RenderOptions)
    # CSG solids over the objects (each object in one at most): exact in the trace mode
    solids: list[Csg] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.ambient = _vec3(self.ambient, "ambient light")
        self.background = _vec3(self.background, "background")
        self.check_solids()

    def check_solids(self) -> None:
        """Each solid's objects are the scene's, each in one solid at most, at most
        MAX_CSG_OBJECTS to a solid."""
        seen: set[int] = set()
        for solid in self.solids:
            if not isinstance(solid, Csg):
                raise InputError(f"scene.solids holds wgshade.Csg solids, got a "
                                 f"{type(solid).__name__}")
            objects = solid.objects()
            if len(objects) > MAX_CSG_OBJECTS:
                raise InputError(f"a CSG solid of {len(objects)} objects; at most "
                                 f"{MAX_CSG_OBJECTS} are supported")
            for index in objects:
                if index >= len(self.objects):
                    raise InputError(f"CSG operand {index} is not an object of the scene "
                                     f"(it has {len(self.objects)})")
                if index in seen:
                    raise InputError(f"object {index} is in more than one CSG solid (or twice "
                                     "in one)")
                seen.add(index)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned world bounds of every object's vertices."""
        if not self.objects:
            return np.zeros(3), np.zeros(3)
        lows = [obj.mesh.vertices.min(axis=0) for obj in self.objects if len(obj.mesh.vertices)]
        highs = [obj.mesh.vertices.max(axis=0) for obj in self.objects if len(obj.mesh.vertices)]
        if not lows:
            return np.zeros(3), np.zeros(3)
        return np.min(lows, axis=0).astype(np.float64), np.max(highs, axis=0).astype(np.float64)
