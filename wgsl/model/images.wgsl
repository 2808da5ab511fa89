//! import textures, mappings
// Rayshade's image textures (imagetext.c, image.c's ImageIndex, textaux.c's TileValue): the
// twin of wgshade/model/images.py and textures.py's image branch, which say what each does.
// An image's floats are laid out by wgshade/gpu/solid_textures.py.
const IMAGE_COLOUR: u32 = 0u;   // (the order of wgshade.scene.textures.IMAGE_COMPONENTS)
const IMAGE_AMBIENT: u32 = 1u;
const IMAGE_DIFFUSE: u32 = 2u;
const IMAGE_SPECULAR: u32 = 3u;
const IMAGE_BODY: u32 = 4u;
const IMAGE_REFLECT: u32 = 5u;
const IMAGE_TRANSP: u32 = 6u;
const IMAGE_SPECPOW: u32 = 7u;
const IMAGE_BUMP: u32 = 8u;
const IMAGE_INDEX: u32 = 9u;
const TILE_OFF: f32 = 0.001;

// TileValue: whether the image is left out at (u, v) by its tile counts.
fn tiled_out(tile: vec2f, uv: vec2f) -> bool {
    let positive = tile > vec2f(TILE_OFF);
    let negative = tile < vec2f(-TILE_OFF);
    if (!any(positive) && !any(negative)) {
        return false;
    }
    let outside = (uv > abs(tile)) | (uv < vec2f(0.0));
    if (all(negative) && any(outside)) {
        return false;
    }
    let within = (uv < -tile) & (uv > vec2f(0.0));
    return any(positive & outside) || any(negative & within);
}

// Pixel (x, y)'s colours (one channel repeated) and alpha (1 without) of the image at `image`.
fn image_pixel(image: u32, head: vec4f, x: u32, y: u32) -> vec4f {
    let index = y * u32(head.x) + x;
    let packed = u32(texture_value(image + 4u + index));
    var colours = vec3f(f32(packed & 255u), f32((packed >> 8u) & 255u), f32(packed >> 16u));
    if (head.z == 1.0) {
        colours = vec3f(colours.x);
    }
    var alpha = 255.0;
    if (head.w > 0.0) {
        alpha = texture_value(image + 4u + u32(head.x * head.y) + index);
    }
    return vec4f(colours, alpha) / 255.0;
}

// ImageIndex: pixel `pixel`, or smooth, blended bilinearly by `within` with the pixels after
// it (the last column and row with the first).
fn image_index(image: u32, head: vec4f, pixel: vec2u, within: vec2f, smoothed: bool) -> vec4f {
    let here = image_pixel(image, head, pixel.x, pixel.y);
    if (!smoothed) {
        return here;
    }
    let next = (pixel + 1u) % vec2u(head.xy);
    let right = image_pixel(image, head, next.x, pixel.y);
    let up = image_pixel(image, head, pixel.x, next.y);
    let both = image_pixel(image, head, next.x, next.y);
    return mix(mix(here, right, within.x), mix(up, both, within.x), within.y);
}

// The surface `base` with its component scaled by `colours`.
fn image_scaled(base: Material, component: u32, colours: vec3f) -> Material {
    var m = base;
    let c = vec4f(colours, 1.0);
    switch component {
        case IMAGE_COLOUR: {
            m.ambient *= c;
            m.diffuse *= c;
            m.specular *= c;
        }
        case IMAGE_AMBIENT: { m.ambient *= c; }
        case IMAGE_DIFFUSE: { m.diffuse *= c; }
        case IMAGE_SPECULAR: { m.specular *= c; }
        case IMAGE_BODY: {
            m.body *= c;
            m.transmitted *= c;   // (the transmitted highlight's colour: translucency x body)
        }
        case IMAGE_REFLECT: { m.surface.y *= colours.x; }
        case IMAGE_TRANSP: { m.surface.z *= colours.x; }
        case IMAGE_SPECPOW: { m.specular.w *= colours.x; }
        case IMAGE_INDEX: { m.surface.w *= colours.x; }
        default: {}
    }
    return m;
}

// The image texture of the record at `at` at the device's `point` (`facing`: the normal there
// facing the ray, which the mapping reads): the material changed (or, for bump, the shading
// normal `shading` moved); the new shading normal.
fn image_textured(at: u32, point: vec3f, facing: vec3f, shading: vec3f) -> vec3f {
    let values = texture_vector(at + 16u);   // component, hi, lo, smooth
    let more = texture_vector(at + 20u);     // tileu, tilev, where its mapping is
    let found = texture_uv(u32(more.z), point, facing);
    if (tiled_out(more.xy, found.uv)) {
        return shading;
    }
    let image = u32(texture_value(at + 3u));
    let head = texture_vector(image);
    let size = head.xy;
    let f = (found.uv - floor(found.uv)) * size;
    let pixel = min(vec2u(f), vec2u(size) - 1u);
    let within = f - vec2f(pixel);
    let smoothed = values.w != 0.0;
    let value = image_index(image, head, pixel, within, smoothed);
    if (head.w > 0.0 && value.w < 0.001) {
        return shading;
    }
    let component = u32(values.x);
    let range = values.y - values.z;
    if (component == IMAGE_BUMP) {
        let next = (pixel + 1u) % vec2u(size);
        let along_u = image_index(image, head, vec2u(next.x, pixel.y), within, smoothed).x;
        let along_v = image_index(image, head, vec2u(pixel.x, next.y), within, smoothed).x;
        return make_bump(shading, found, values.z + (along_u - value.x) * range,
                         values.z + (along_v - value.x) * range);
    }
    var colours = value.rgb;
    var base = material;
    if (component == IMAGE_COLOUR) {
        let surface = texture_value(at + 2u);
        if (surface > 0.0) {
            base = texture_surface(u32(surface));
        }
    } else {
        colours = values.z + colours * range;
    }
    let changed = image_scaled(base, component, colours);
    if (head.w > 0.0 && value.w < 0.999) {
        blend_surface(changed, value.w);
    } else {
        material = changed;
    }
    return shading;
}
