"""The camera: Rayshade's eye, look point, up and field of view, or a calibrated pinhole."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from wgshade.scene.errors import InputError, Vec3, _vec3, check_size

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
    `Camera.from_intrinsics` makes one from fx, fy, cx, cy and a pose (or an orthographic
    one from its pixels per scene unit).
    `projection` "orthographic": parallel rays along the view direction through a picture
    `view_height` scene units high (None: the height the vertical fov spans at the look
    point), centred on the eye's line of sight; the fov then only sets that default.
    `aperture` (Rayshade's): depth of field in the trace mode, each sample's ray from a point
    of a lens square `aperture` each way from the eye (in the picture's plane), towards where
    the pixel's pinhole ray is `focaldist` from the eye (None: the look point's distance);
    `lens` is that point for one sample, -1 to 1 each way (the renderer's samples set it, and
    with it where the sample's shadow rays aim on an extended light, as Rayshade's sample
    number does both).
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
    aperture: float = 0.0
    focaldist: float | None = None
    lens: tuple[float, float] = (0.0, 0.0)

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
        if not (math.isfinite(self.aperture) and self.aperture >= 0.0):
            raise InputError(f"the aperture must be a number >= 0, got {self.aperture}")
        if self.focaldist is not None and not (math.isfinite(self.focaldist)
                                               and self.focaldist > 0.0):
            raise InputError(f"the focal distance must be a number above 0, got "
                             f"{self.focaldist}")
        if self.principal is not None:
            principal = np.asarray(self.principal, np.float64).reshape(-1)
            if principal.shape != (2,) or not np.all(np.isfinite(principal)):
                raise InputError(f"the principal point must be two finite numbers (cx, cy), "
                                 f"got {self.principal!r}")
            self.principal = (float(principal[0]), float(principal[1]))

    @classmethod
    def from_intrinsics(cls, fx: float, fy: float, cx: float, cy: float, width: int,
                        height: int, pose: object, kind: str = "camera_to_world",
                        convention: str = "opencv", projection: str = "perspective") -> Camera:
        """A pinhole camera from its intrinsics (focal lengths and principal point in pixels,
        OpenCV's convention: pixel (i, j)'s centre at (i, j)) and a 4x4 rigid `pose`, either
        camera-to-world or world-to-camera (`kind`), in OpenCV's axes (x right, y down, z
        forward) or OpenGL's (x right, y up, z backward).

        `projection` "orthographic": an affine camera, pixel (fx x + cx, fy y + cy) for the
        point (x, y, z) in OpenCV's camera axes; fx = fy (square pixels) are pixels per scene
        unit, and the picture is height / fy units high. Its fov spans that height at the look
        point, one unit in front of the eye."""
        if projection not in PROJECTIONS:
            raise InputError(f"unknown projection {projection!r}; choose one of "
                             f"{', '.join(PROJECTIONS)}")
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
        orthographic = projection == "orthographic"
        if orthographic and not math.isclose(fx, fy, rel_tol=1e-9):
            raise InputError(f"an orthographic camera's pixels are square: fx and fy (pixels "
                             f"per scene unit) must be equal, got fx={fx}, fy={fy}")
        return cls(eye=tuple(centre), look=tuple(centre + forward), up=tuple(up),
                   fov=math.degrees(2.0 * math.atan(width / (2.0 * fx))),
                   vfov=math.degrees(2.0 * math.atan(height / (2.0 * fy))),
                   width=width, height=height, projection=projection,
                   view_height=height / float(fy) if orthographic else None,
                   principal=(float(cx), float(cy)))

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
