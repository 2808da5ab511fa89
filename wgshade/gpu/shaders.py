"""The illumination model's choices compiled into the WGSL that lights (Model), and the straight
code written out for its sums of lights and its runs of pixels."""

from __future__ import annotations

from dataclasses import dataclass

from wgshade.scene.options import POWER_MODELS

# WGSL's extension for the primitive's index, which object and face outputs read.
PRIMITIVE_INDEX = "enable primitive_index;\n"
# Deferred lighting's passes lighting pixels, which light REPEATED_LIGHTING_PIXELS of a run an
# invocation from a pipeline's second use on, in straight code (in a loop llvmpipe reads the
# model's uniforms lane by lane): 4-7% less processor time a frame than 1 (2, 8 and 64
# lights, 512x512 and 1024x1024), but 50 ms more to make the pipeline, which a single
# picture (a cold `wgshade render`) does not win back. The trace mode lights 1: its rays'
# code is large.
LIGHTING_RUNS = ("light_runs", "colour_runs")
REPEATED_LIGHTING_PIXELS = 4
# What each of them does to a pixel of the run (covered_runs.wgsl)
LIGHTING_CALLS = {"light_runs": "write_pixel({}, divisor);",
                  "colour_runs": "colour_pixel({}, repeated);"}


def lighting_calls(entry_point: str, pixels: int) -> dict[str, str]:
    """The straight code of light_runs and colour_runs (covered_runs.wgsl): `pixels` calls in
    the one being built, one in the other. Only what is lit is written: the code's size costs
    the pipeline's making (50 ms for 4 pixels), even where an override would leave it out."""
    return {f"{name.upper()}_PIXELS": "\n    ".join(
        call.format(f"first + {k}u * stride")
        for k in range(pixels if name == entry_point else 1))
        for name, call in LIGHTING_CALLS.items()}


# Each light's kind is built into the sum over lights: lavapipe runs a loop that reads the
# kind 2-3 times slower. Lighting per vertex, the sum is unrolled up to UNROLLED_LIGHTS; per
# pixel, it is a loop over each run of lights of one kind, since 16 or more unrolled terms
# there ran 1.5-2 times slower. Beyond MAX_LIGHT_RUNS terms or runs, one loop reads each kind.
UNROLLED_LIGHTS = 64
MAX_LIGHT_RUNS = 64


def light_capacity(light_count: int) -> int:
    """The uniform light array's length: WGSL arrays cannot be empty."""
    return max(light_count, 1)


def light_runs(light_kinds: tuple[int, ...]) -> list[tuple[int, int, int]]:
    """(first, end, kind) of each run of consecutive lights of one kind."""
    runs: list[tuple[int, int, int]] = []
    for index, kind in enumerate(light_kinds):
        if runs and runs[-1][2] == kind:
            runs[-1] = (runs[-1][0], index + 1, kind)
        else:
            runs.append((index, index + 1, kind))
    return runs


def light_sum(light_kinds: tuple[int, ...], unrolled: bool) -> str:
    """WGSL that adds every light's term to `intensity`, in illuminate(), in the lights' order."""
    runs = light_runs(light_kinds)
    if unrolled and len(light_kinds) <= UNROLLED_LIGHTS:
        runs = [(index, index + 1, kind) for index, kind in enumerate(light_kinds)]
    elif len(runs) > MAX_LIGHT_RUNS:
        runs = [(0, len(light_kinds), -1)]
    statements = []
    for first, end, kind in runs:
        kind_code = "u32(lights[i].position.w)" if kind < 0 else f"{kind}u"
        if end - first == 1 and kind >= 0:
            statements.append(
                f"intensity += light_term(lights[{first}], {kind}u, point, normal, view, "
                "diffuse);")
        else:
            statements.append(
                f"for (var i = {first}u; i < {end}u; i++) {{\n"
                f"        intensity += light_term(lights[i], {kind_code}, point, normal, view, "
                "diffuse);\n"
                "    }")
    return "\n    ".join(statements)


@dataclass(frozen=True)
class Model:
    """The illumination model's choices, compiled into whichever pass lights (WGSL overrides)."""

    light_kinds: tuple[int, ...]   # per light: 0 directional, 1 point, 2 attenuated point
    specular: str
    power: str
    viewer: str
    clamp_lights: bool
    model: str = "empirical"
    fresnel: str = "exact"
    radiosity: bool = False   # vertex colours are a radiosity solution (RADIOSITY)
    translucent: bool = False   # some surface lets lights behind it through (TRANSLUCENT)
    texture_kinds: int = 0   # bit k: some object has a solid texture of kind k (TEXTURE_KINDS)
    textures_in_head: bool = False   # the solid textures' buffer lies in its uniform head
    atmosphere: bool = False   # the scene has atmospheric effects (ATMOSPHERE)

    def constants(self) -> dict[str, float]:
        return {"SPECULAR_MODEL": 0 if self.specular == "phong" else 1,
                "POWER_MODEL": POWER_MODELS.index(self.power),
                "VIEWER_INFINITE": 1 if self.viewer == "infinite" else 0,
                "CLAMP_LIGHTS": 1 if self.clamp_lights else 0,
                "PHYSICAL": 1 if self.model == "physical" else 0,
                "CONSTANT_HALFWAY": 1 if (self.viewer == "infinite"
                                          and self.specular == "blinn") else 0,
                "FRESNEL_SCHLICK": 1 if self.fresnel == "schlick" else 0,
                "RADIOSITY": 1 if self.radiosity else 0,
                "TRANSLUCENT": 1 if self.translucent else 0,
                "TEXTURE_KINDS": self.texture_kinds,
                "TEXTURES_IN_HEAD": 1 if self.textures_in_head else 0,
                "ATMOSPHERE": 1 if self.atmosphere else 0}


# The model the passes that light nothing are compiled with (covered_runs.wgsl's finders): no
# light, so that any scene's lights buffer is large enough for it.
UNLIT_MODEL = Model((), "phong", "exact", "local", False)


# The trace mode's light sum where its lights are lit a group a pass (trace.wgsl's
# light_group): each light's kind read from it.
GROUPED_LIGHT_SUM = """for (var i = light_group.first; i < light_group.end; i++) {
        intensity += light_term(lights[i], u32(lights[i].position.w), point, normal, view,
                                diffuse);
    }"""


def model_substitutions(model: Model | None, per_vertex: bool = False,
                        grouped: bool = False) -> dict[str, str]:
    """The light sum and light array of a module; a pass that does not light has neither."""
    kinds = model.light_kinds if model is not None else ()
    return {"LIGHT_SUM": GROUPED_LIGHT_SUM if grouped else light_sum(kinds, unrolled=per_vertex),
            "LIGHT_CAPACITY": str(light_capacity(len(kinds)))}
