//! import normalise, covered_runs, surface_texel, surface_ids, illumination
//! provides pixel_source, lighting_bindings
// The output pass's source for deferred Phong shading: the model at each covered pixel, from
// the unit normal and object index that phong_deferred.wgsl left in the surface target, at
// the world point that the pixel's depth puts under its centre.
@group({{output}}) @binding({{output.source}}) var surface: texture_storage_2d<rg32uint, read>;
@group({{output}}) @binding({{output.depth}}) var depth: texture_depth_2d;
// (clamped at the edges: covered_runs.wgsl gathers depths with it)
@group({{output}}) @binding({{output.edge_sampler}}) var edge_clamped: sampler;
// The lit colour, where a frame is lit to find its peak (or the trace mode sums groups of
// lights), then encoded from here (encode_runs, covered_runs.wgsl): 16-bit floats in a buffer,
// as lavapipe stores them faster than a storage texture's texels.
@group({{output}}) @binding({{output.lit_colours}}) var<storage, read_write> lit_colours: array<vec2u>;
@group({{lighting}}) @binding({{lighting.frame}}) var<uniform> frame: Frame;
@group({{lighting}}) @binding({{lighting.lights}}) var<uniform> lights: array<Light, {{LIGHT_CAPACITY}}>;
// A uniform array, not a storage one: llvmpipe reads storage buffers one lane at a time.
@group({{lighting}}) @binding({{lighting.materials}}) var<uniform> materials: array<Material, {{MATERIAL_CAPACITY}}>;
@group({{lighting}}) @binding({{lighting.power_table}}) var<storage, read> power_table: array<f32>;
// Rayshade's noise tables and the scene's solid textures (wgshade/gpu/solid_textures.py).
@group({{lighting}}) @binding({{lighting.solid_textures}}) var<storage, read> solid_textures: array<f32>;
// Its first TEXTURE_HEAD_FLOATS again, where llvmpipe gathers them at once (textures.wgsl).
@group({{lighting}}) @binding({{lighting.texture_head}}) var<uniform> texture_head: array<vec4f, {{TEXTURE_HEAD_WORDS}}>;
// The scene's count of materials, up to PICKED_MATERIALS; one more stands for any more.
const MATERIAL_COUNT: u32 = {{MATERIAL_COUNT}}u;

// The covered pixel's material, which illuminate() reads.
var<private> material: Material;

// Among a few materials, one is picked by selects between uniform loads, where indexing by the
// pixel's object gathers lane by lane (for 2 materials the output pass took 27 ms against 35
// at 1024x1024). With one material this is a constant load.
const PICKED_MATERIALS: u32 = {{PICKED_MATERIALS}}u;

fn pixel_material(index: u32) -> Material {
    if (MATERIAL_COUNT > PICKED_MATERIALS) {
        return materials[index];
    }
    var chosen = materials[0];
    for (var slot = 1u; slot < min(MATERIAL_COUNT, PICKED_MATERIALS); slot++) {
        let candidate = materials[slot];
        let take = index == slot;
        chosen = Material(select(chosen.ambient, candidate.ambient, take),
                          select(chosen.diffuse, candidate.diffuse, take),
                          select(chosen.specular, candidate.specular, take),
                          select(chosen.surface, candidate.surface, take),
                          select(chosen.body, candidate.body, take),
                          select(chosen.physical, candidate.physical, take),
                          select(chosen.extinction, candidate.extinction, take),
                          select(chosen.translucent, candidate.translucent, take),
                          select(chosen.transmitted, candidate.transmitted, take));
    }
    return chosen;
}

fn world_point(pixel: vec2u, depth_value: f32) -> vec3f {
    let centre = vec2f(pixel) + frame.viewport.zw + 0.5;
    let world = frame.pixel_to_world * vec4f(centre, depth_value, 1.0);
    return world.xyz / world.w;
}

// The way of the pixel's ray from the eye: for a perspective camera, from its point at
// infinity (depth 0), as a point near the eye loses the way to rounding.
fn pixel_way(pixel: vec2u) -> vec3f {
    if (frame.orthographic > 0.0) {
        return -frame.view_direction.xyz;
    }
    let centre = vec2f(pixel) + frame.viewport.zw + 0.5;
    let far = frame.pixel_to_world * vec4f(centre, 0.0, 1.0);
    let way = far.xyz - far.w * frame.eye.xyz;
    return safe_normalise(select(-way, way, dot(way, frame.view_direction.xyz) < 0.0));
}

// Branch-free (see normalise.wgsl): background is lit too, as nonsense, and then dropped.
// Background is where nothing was drawn: depth 0, its clear value. (The surface target is not
// cleared: there it holds whatever the pixel had before.)
// surface_objects.wgsl or surface_faces.wgsl tells the pixel's object from the surface's
// index.
fn linear_pixel(pixel: vec2u) -> vec4f {
    let texel = textureLoad(surface, pixel);
    let index = surface_index(texel);
    let object = surface_object(index);
    material = pixel_material(min(object.x, {{MATERIAL_CAPACITY}}u - 1u));
    let depth_value = textureLoad(depth, pixel, 0);
    record_attributes(pixel, index, object, depth_value);
    // Scenes with vertex colours are lit in the render pass (phong_forward), not here. The
    // background's stale normal is zeroed: it sends the trace mode no shadow rays.
    // In the trace mode a CSG solid is seen by a ray (solids.wgsl); else what was drawn.
    // (the background's point: one on its pixel's ray, where the trace mode's ray may meet
    // an exact shape)
    let seen = seen_surface(object.x, world_point(pixel, select(0.5, depth_value,
                                                                depth_value > 0.0)),
                            select(vec3f(0.0), surface_normal(texel), depth_value > 0.0),
                            depth_value > 0.0);
    // plus, in the trace mode, what the mirror reflects (untraced.wgsl, trace.wgsl)
    // (seen.colour: the solid textures' colour there, which scale ambient and diffuse)
    let colour = reflected(seen.point, seen.normal,
                           illuminate(seen.point, seen.normal,
                                      pixel_colour(seen.point, seen.normal) * seen.colour));
    note_loop_limit();   // (the trace mode's: whether llvmpipe cut its loops short)
    if (ATMOSPHERE) {   // the eye's ray through the air: the background too (atmosphere.wgsl)
        let background = unlit_share() * output.background.rgb;
        return vec4f(seen_through_air(seen.point, pixel_way(pixel), seen.covered,
                                      select(background, colour, seen.covered),
                                      unlit_share()), 1.0);
    }
    return select(vec4f(0.0), vec4f(colour, 1.0), seen.covered);
}

fn unpacked_lit(packed: vec2u) -> vec4f {
    return vec4f(unpack2x16float(packed.x), unpack2x16float(packed.y));
}

fn lit_colour(pixel: vec2u) -> vec4f {
    return unpacked_lit(lit_colours[pixel.y * output.width + pixel.x]);
}

// The lit colour into lit_colours, to be encoded from there (colour_runs, encode_runs in
// covered_runs.wgsl); in the trace mode's groups of lights, the sum so far. Frame and
// sequence normalisation fold the finished colour into the peak.
// A `repeated` pixel, which another invocation lights too, writes nothing.
fn colour_pixel(pixel: vec2u, repeated: bool) {
    let colour = linear_pixel(vec2u(min(pixel.x, output.width - 1u), pixel.y));
    if (pixel.x < output.width && !repeated) {
        let total = summed(pixel, colour);
        lit_colours[pixel.y * output.width + pixel.x] = vec2u(pack2x16float(total.rg),
                                                              pack2x16float(total.ba));
        if ((NORMALISE_MODE == NORMALISE_FRAME || NORMALISE_MODE == NORMALISE_SEQUENCE)
            && summed_in_full()) {
            fold_into_peak(peak_share(total));
        }
    }
}
