//! import textures
// Rayshade's mappings of a shading point to a texture's (u, v) (mapping.c, texture.c's
// TextToUV, each primitive's UV function): the twin of wgshade/model/mappings.py, which says
// what each does. A mapping's floats are laid out by wgshade/gpu/solid_textures.py.
const MAP_UV: u32 = 0u;
const MAP_SPHERICAL: u32 = 1u;
const MAP_CYLINDRICAL: u32 = 2u;
const MAP_PLANAR: u32 = 3u;
// (the order of wgshade.scene.shapes.SHAPE_KINDS)
const PRIM_SPHERE: i32 = 0;
const PRIM_DISC: i32 = 2;
const PRIM_CYLINDER: i32 = 3;
const PRIM_CONE: i32 = 4;
const PRIM_TORUS: i32 = 5;
const PRIM_PLANE: i32 = 6;
const PRIM_POLY: i32 = 7;
const MAP_EPSILON: f32 = 1e-5;   // Rayshade's
const TURN: f32 = 6.283185307179586;

struct Mapped {
    uv: vec2f,
    dpdu: vec3f,   // unit, in the device's coordinates
    dpdv: vec3f,
}

// (u, v) and dpdu, dpdv as one of Rayshade's UV functions gives them
struct PrimitiveUv {
    uv: vec2f,
    dpdu: vec3f,
    dpdv: vec3f,
}

// The mesh triangle at the shading point, which the trace mode's hits set (the raster modes
// leave them: (0, 0)): the point's weights of its second and third corners, and its corners'
// (u, v) where its mesh has them.
var<private> triangle_weights: vec2f;
var<private> triangle_corners: array<vec2f, 3>;

// triangle.c's TriangleUV (wgshade/model/mappings.py's triangle_uv): the corners' (u, v)
// blended, or without them v the third corner's weight and u the second's share of the
// first two's.
fn triangle_uv(blended: bool) -> vec2f {
    let b = vec3f(1.0 - triangle_weights.x - triangle_weights.y, triangle_weights);
    if (blended) {
        return b.x * triangle_corners[0] + b.y * triangle_corners[1] + b.z * triangle_corners[2];
    }
    return vec2f(select(b.y / (b.x + b.y), 0.0, abs(b.z - 1.0) < MAP_EPSILON), b.z);
}

// Three rows from `at` applied to (p, w).
fn rows_applied(at: u32, p: vec3f, w: f32) -> vec3f {
    let q = vec4f(p, w);
    return vec3f(dot(texture_vector(at), q), dot(texture_vector(at + 4u), q),
                 dot(texture_vector(at + 8u), q));
}

fn unit_or_zero_vector(v: vec3f) -> vec3f {
    let length_squared = dot(v, v);
    return select(vec3f(0.0), v * inverseSqrt(length_squared), length_squared > 0.0);
}

// acos(cosine) / 2 pi (0 above 1, 1/2 below -1), 1 less it where `below`.
fn around(cosine: f32, below: bool) -> f32 {
    var share = acos(clamp(cosine, -1.0, 1.0)) / TURN;
    share = select(share, 0.0, cosine > 1.0);
    share = select(share, 0.5, cosine < -1.0);
    return select(share, 1.0 - share, below);
}

fn sphere_uv(n: vec3f) -> vec2f {
    let phi = acos(clamp(-n.z, -1.0, 1.0));
    let v = phi / 3.141592653589793;
    if (abs(v) < MAP_EPSILON || abs(v - 1.0) < MAP_EPSILON) {
        return vec2f(0.0, v);
    }
    return vec2f(around(n.x / sin(phi), n.y <= 0.0), v);
}

// The primitive's (u, v) at the device's `point`, with its directions in primitive space.
fn primitive_uv(at: u32, point: vec3f, facing: vec3f) -> PrimitiveUv {
    let head = texture_vector(at);
    let kind = i32(head.y);
    let e_x = vec3f(1.0, 0.0, 0.0);
    let e_y = vec3f(0.0, 1.0, 0.0);
    if (kind < 0) {   // a mesh's triangle (z: whether its mesh has uvs)
        return PrimitiveUv(triangle_uv(head.z > 0.0), e_x, e_y);
    }
    if (kind == 1) {   // a box
        return PrimitiveUv(vec2f(0.0), e_x, e_y);
    }
    let c = rows_applied(at + 16u, point, 1.0);
    let prim = rows_applied(at + 28u, c, 1.0);
    if (kind == PRIM_POLY) {
        return PrimitiveUv(prim.xy, e_x, e_y);
    }
    // (the shape's z row: its normal in the device's coordinates)
    let side = select(-1.0, 1.0, dot(facing, texture_vector(at + 24u).xyz) >= 0.0);
    let tangent = vec3f(-c.y, c.x, 0.0);
    var result = PrimitiveUv(vec2f(0.0), e_x, e_y);
    let radius = length(c.xy);
    if (kind == PRIM_SPHERE) {
        let n = unit_or_zero_vector(c);
        let dpdu = unit_or_zero_vector(vec3f(-n.y, n.x, 0.0));
        result = PrimitiveUv(sphere_uv(n), dpdu, cross(n, dpdu));
    } else if (kind == PRIM_PLANE) {
        result = PrimitiveUv(vec2f(side * c.x, c.y), side * e_x, e_y);
    } else if (kind == PRIM_DISC) {
        let centre = vec3f(texture_vector(at + 28u).w, texture_vector(at + 32u).w,
                           texture_vector(at + 36u).w);
        let distance = length(prim - centre);
        let dpdv = vec3f(c.xy, 0.0);
        let dpdu = cross(dpdv, vec3f(0.0, 0.0, side));
        let cosine = prim.x / distance;
        let u = select(around(cosine, prim.y < 0.0), 0.5, abs(cosine) > 1.0);
        result = PrimitiveUv(select(vec2f(u, radius), vec2f(0.0), distance * distance < MAP_EPSILON),
                             dpdu, dpdv);
    } else if (kind == PRIM_CYLINDER) {
        result = PrimitiveUv(vec2f(around(c.x / radius, c.y < 0.0), c.z), tangent,
                             vec3f(0.0, 0.0, 1.0));
    } else if (kind == PRIM_CONE) {
        let start = head.z;
        let cosine = c.x / c.z;
        let u = select(around(cosine, c.y < 0.0 && abs(cosine) <= 1.0), 0.0, c.z < MAP_EPSILON);
        result = PrimitiveUv(vec2f(u, (c.z - start) / (1.0 - start)), tangent, c);
    } else if (kind == PRIM_TORUS) {
        let u = around(c.x / radius, c.y < 0.0);
        let v = around(-(radius - 1.0) / head.z, c.z > 0.0);
        let ring = c - vec3f(c.xy / radius, 0.0);
        result = PrimitiveUv(vec2f(u, v), tangent, cross(side * unit_or_zero_vector(ring), tangent));
    }
    // (canonical directions into primitive space)
    result.dpdu = rows_applied(at + 28u, result.dpdu, 0.0);
    result.dpdv = rows_applied(at + 28u, result.dpdv, 0.0);
    return result;
}

// A spherical, cylindrical or planar mapping's (u, v) of a model point, directions in model
// space (the kinds' own: wgshade/model/mappings.py object_uv).
fn object_uv(at: u32, kind: u32, model: vec3f) -> PrimitiveUv {
    let n = rows_applied(at + 16u, model, 1.0);
    let up = vec3f(texture_vector(at + 24u).xyz);
    if (kind == MAP_PLANAR) {
        // (planar's rows are the inverse of its axes' columns: the axes, for its directions,
        // are the inverse's columns, here found as the rows' cross products)
        let r0 = texture_vector(at + 16u).xyz;
        let r1 = texture_vector(at + 20u).xyz;
        let r2 = texture_vector(at + 24u).xyz;
        return PrimitiveUv(n.xy, unit_or_zero_vector(cross(r1, r2)),
                           unit_or_zero_vector(cross(r2, r0)));
    }
    if (kind == MAP_SPHERICAL) {
        let length_n = length(n);
        let unit_n = n / length_n;
        let r0 = texture_vector(at + 16u).xyz;
        let r1 = texture_vector(at + 20u).xyz;
        let direction = unit_n.x * r0 + unit_n.y * r1 + unit_n.z * up;
        let across = unit_or_zero_vector(cross(up, direction));
        return PrimitiveUv(select(sphere_uv(unit_n), vec2f(0.0), length_n == 0.0), across,
                           cross(direction, across));
    }
    let radius = length(n.xy);
    let u = select(around(n.x / radius, n.y < 0.0), 0.0, radius < MAP_EPSILON);
    return PrimitiveUv(vec2f(u, n.z), unit_or_zero_vector(cross(up, model)), up);
}

// TextToUV: the texture's (u, v) at the device's `point` by its mapping at `at`, on the
// current object's primitive; `facing`: the normal there facing the ray.
fn texture_uv(at: u32, point: vec3f, facing: vec3f) -> Mapped {
    let kind = u32(texture_value(at));
    var found: PrimitiveUv;
    if (kind == MAP_UV) {
        found = primitive_uv(at, point, facing);
    } else {
        found = object_uv(at, kind, rows_applied(at + 4u, point, 1.0));
    }
    let dpdu = rows_applied(at + 40u, found.dpdu, 0.0);
    let dpdv = rows_applied(at + 40u, found.dpdv, 0.0);
    let normal = unit_or_zero_vector(facing);
    let mix_u = texture_vector(at + 52u).xyz;
    let mix_v = texture_vector(at + 56u).xyz;
    let own_u = texture_vector(at + 60u).xyz;
    let own_v = texture_vector(at + 64u).xyz;
    let uv = vec2f(dot(own_u, vec3f(found.uv, 1.0)), dot(own_v, vec3f(found.uv, 1.0)));
    return Mapped(uv, unit_or_zero_vector(mix_u.x * dpdu + mix_u.y * dpdv + mix_u.z * normal),
                  unit_or_zero_vector(mix_v.x * dpdu + mix_v.y * dpdv + mix_v.z * normal));
}
