"""Materials from mesh files: OBJ's MTL statements, glTF's metallic-roughness, a plain colour."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from wgshade.scene.materials import Material

# Materials read from mesh files, mapped onto the notes' model. A file's ambient colour
# (MTL's Ka) is not taken: exporters fill it with 0 or 1 alike, and with Ia = 1 a Ka of 1
# washes a surface out. The ambient term is the diffuse colour at Rayshade's default ratio
# instead (ambient 0.1 to diffuse 0.6): the surface's own colour, dimly, where no light falls.
AMBIENT_OF_DIFFUSE = 0.1 / 0.6
DIELECTRIC_REFLECTANCE = 0.04   # glTF's specular colour of every non-metal
MAX_FILE_SPECPOW = 1000.0       # MTL's Ns runs 0..1000


def coloured_material(colour: Sequence[float], name: str = "") -> Material:
    """The default surface in a colour (0..1): a file's one vertex or face colour."""
    rgb = tuple(float(c) for c in colour[:3])
    return replace(Material(), ambient=tuple(c * AMBIENT_OF_DIFFUSE for c in rgb), diffuse=rgb,
                   name=name)


def mtl_material(statements: dict[str, object], name: str = "") -> Material:
    """An OBJ file's MTL material: Kd the diffuse and Ks the specular colour (none where
    not given), Ns the exponent (at least 1; the default surface's 12 where not given)."""
    default = Material()
    diffuse = tuple(np.asarray(statements.get("kd", default.diffuse), float).reshape(-1)[:3])
    specular = tuple(np.asarray(statements.get("ks", (0.0, 0.0, 0.0)), float).reshape(-1)[:3])
    specpow = float(np.clip(float(statements.get("ns", default.specpow)),  # type: ignore[arg-type]
                            1.0, MAX_FILE_SPECPOW))
    return Material(ambient=tuple(c * AMBIENT_OF_DIFFUSE for c in diffuse), diffuse=diffuse,
                    specular=specular, specpow=specpow, name=name)


def pbr_material(base_colour: Sequence[float], metallic: float | None,
                 roughness: float | None, name: str = "") -> Material:
    """glTF's metallic-roughness material on the notes' model: base colour B (0..1),
    metallic m and roughness r (1 where the file leaves them out, as glTF says). The diffuse
    colour is B (1 - m); the specular colour the reflectance at normal incidence, 0.04 for a
    dielectric and B for a metal, mixed by m; the exponent n = 2 / a^2 - 2 with a = r^2 (the
    Blinn exponent whose lobe matches a microfacet distribution of that roughness), 1..1000."""
    base = np.asarray(base_colour, float).reshape(-1)[:3]
    m = 1.0 if metallic is None else float(np.clip(metallic, 0.0, 1.0))
    r = 1.0 if roughness is None else float(np.clip(roughness, 0.0, 1.0))
    alpha = max(r * r, 1e-3)
    diffuse = base * (1.0 - m)
    specular = DIELECTRIC_REFLECTANCE * (1.0 - m) + base * m
    return Material(ambient=tuple(base * AMBIENT_OF_DIFFUSE), diffuse=tuple(diffuse),
                    specular=tuple(specular),
                    specpow=float(np.clip(2.0 / alpha ** 2 - 2.0, 1.0, MAX_FILE_SPECPOW)),
                    name=name)


def file_material(visual: object) -> Material | None:
    """A trimesh visual's material on the notes' model, its base-colour texture with it (None:
    the file gives none)."""
    kind = getattr(visual, "kind", None)
    if kind in ("vertex", "face"):
        colours = np.asarray(visual.vertex_colors if kind == "vertex"  # type: ignore[attr-defined]
                             else visual.face_colors)[:, :3]  # type: ignore[attr-defined]
        if len(colours) and np.all(colours == colours[0]):
            return coloured_material(colours[0] / 255.0, f"{kind} colour")
        # Colours that vary are the mesh's vertex colours, on a white surface.
        return coloured_material((1.0, 1.0, 1.0), f"{kind} colours")
    material = getattr(visual, "material", None)
    if material is None:
        return None
    name = str(getattr(material, "name", "") or "")
    if hasattr(material, "baseColorFactor"):          # glTF's PBRMaterial
        factor = material.baseColorFactor
        base = (1.0, 1.0, 1.0) if factor is None else np.asarray(factor, float)[:3] / (
            255.0 if np.asarray(factor).dtype.kind in "ui" else 1.0)
        mapped = pbr_material(base, material.metallicFactor, material.roughnessFactor, name)
        image = getattr(material, "baseColorTexture", None)
    else:                                             # OBJ's MTL, through SimpleMaterial
        statements = {key.lower(): value for key, value in
                      (getattr(material, "kwargs", None) or {}).items()}
        mapped = mtl_material(statements, name)
        image = getattr(material, "image", None)
    if image is None:
        return mapped
    # The base-colour texture: glTF multiplies it by the base colour, MTL's map_Kd replaces
    # Kd (trimesh leaves Kd as the file says), so both scale the mapped colours as given.
    return replace(mapped, texture=np.asarray(image.convert("RGB")))
