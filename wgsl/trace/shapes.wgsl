//! import bvh
//! provides slots
// Rayshade's primitives met exactly (its libobj: sphere.c, box.c, disc.c, cylinder.c, cone.c,
// torus.c, plane.c), each a canonical shape (wgshade/scene/shapes.py) that a ray meets in the
// shape's own coordinates: the ray is moved there by the shape's inverse transform, its
// direction not made unit again, so that a distance along it is the world's.
// Each shape: three rows of the transform from the device's coordinates into its own, then
// (kind, parameter, where a poly's outline begins, 0); after them the polys' outlines, two
// corners (x, y) a vec4. A slot that holds one has SHAPE_SLOT in its first corner's w and
// the shape's index in its x.
@group({{trace}}) @binding({{trace.shapes}}) var<storage, read> trace_shapes: array<vec4f>;
// Which kinds of shape the scene has (bit k: kind k), 0 where every slot is a triangle: the
// code of kinds absent is compiled away (llvmpipe compiles each walk's copy of every test).
override SHAPE_KINDS: u32 = 0u;
const SHAPE_SLOT: f32 = 2.0;
const NOT_A_SHAPE: u32 = 0xFFFFFFFFu;
// (the order of wgshade.scene.shapes.SHAPE_KINDS)
const SPHERE: u32 = 0u;
const BOX: u32 = 1u;
const DISC: u32 = 2u;
const CYLINDER: u32 = 3u;
const CONE: u32 = 4u;
const TORUS: u32 = 5u;
const PLANE: u32 = 6u;
const POLY: u32 = 7u;
// Rayshade's edge-on test of discs and planes (EPSILON against the unit direction's cosine).
const EDGE_ON: f32 = 1e-5;
// A plane wins a tie with a surface in it (a box's face on the floor, a polygon laid on it), as
// Rayshade's lists test their unbounded objects first and keep the first of equal hits: its
// distance is taken this share of the ray's magnitudes nearer, more than the rounding of two
// distances (about 1e-7 of them each) and far less than a ray's offset (6e-5).
const PLANE_TIE: f32 = 2e-6;

fn has_kind(kind: u32) -> bool {
    return (SHAPE_KINDS & (1u << kind)) != 0u;
}

fn slot_shape(slot: u32) -> u32 {
    let head = bvh_triangles[3u * slot];
    return select(NOT_A_SHAPE, u32(head.x), SHAPE_KINDS != 0u && head.w == SHAPE_SLOT);
}

fn into_shape(shape: u32, point: vec3f, w: f32) -> vec3f {
    return vec3f(dot(trace_shapes[4u * shape].xyz, point) + w * trace_shapes[4u * shape].w,
                 dot(trace_shapes[4u * shape + 1u].xyz, point) + w * trace_shapes[4u * shape + 1u].w,
                 dot(trace_shapes[4u * shape + 2u].xyz, point) + w * trace_shapes[4u * shape + 2u].w);
}

// The first of two distances (near <= far) beyond `after`, else MISSED.
fn first_after(near: f32, far: f32, after: f32) -> f32 {
    return select(select(MISSED, far, far > after), near, near > after);
}

// The distances where a ray meets a circle or sphere of radius 1 about the origin, in 2 or 3
// dimensions (origin o, direction d): from its nearest approach, as the difference of nearly
// equal squares would lose them; (MISSED, MISSED) where it passes by.
fn unit_crossings(o: vec3f, d: vec3f) -> vec2f {
    let a = dot(d, d);
    let middle = -dot(o, d) / a;
    let closest = o + middle * d;
    let half_squared = (1.0 - dot(closest, closest)) / a;
    if (!(half_squared >= 0.0) || a < 1e-30) {
        return vec2f(MISSED);
    }
    let half = sqrt(half_squared);
    return vec2f(middle - half, middle + half);
}

fn sphere_distance(o: vec3f, d: vec3f, after: f32) -> f32 {
    let crossings = unit_crossings(o, d);
    return first_after(crossings.x, crossings.y, after);
}

fn box_distance(o: vec3f, d: vec3f, after: f32) -> f32 {
    let inverse = slab_inverse(d);
    let t0 = (vec3f(-1.0) - o) * inverse;
    let t1 = (vec3f(1.0) - o) * inverse;
    let near = max(max(min(t0.x, t1.x), min(t0.y, t1.y)), min(t0.z, t1.z));
    let far = min(min(max(t0.x, t1.x), max(t0.y, t1.y)), max(t0.z, t1.z));
    return select(MISSED, first_after(near, far, after), near <= far);
}

// Where the ray meets z = 0 within `radius_squared` of the axis (a disc), or anywhere (a plane:
// radius_squared MISSED); edge-on rays miss, as Rayshade's.
fn flat_distance(o: vec3f, d: vec3f, after: f32, radius_squared: f32) -> f32 {
    if (abs(d.z) < EDGE_ON * length(d)) {
        return MISSED;
    }
    let t = -o.z / d.z;
    let at = o.xy + t * d.xy;
    return select(MISSED, t, t > after && dot(at, at) <= radius_squared);
}

fn within(value: f32, low: f32, high: f32) -> bool {
    return value >= low && value <= high;
}

// The first of two crossings beyond `after` whose height z lies in low..high (an open tube).
fn first_on_tube(crossings: vec2f, o: vec3f, d: vec3f, after: f32, low: f32, high: f32) -> f32 {
    let near_on = crossings.x > after && within(o.z + crossings.x * d.z, low, high);
    let far_on = crossings.y > after && within(o.z + crossings.y * d.z, low, high);
    return select(select(MISSED, crossings.y, far_on), crossings.x, near_on);
}

fn cylinder_distance(o: vec3f, d: vec3f, after: f32) -> f32 {
    let crossings = unit_crossings(vec3f(o.xy, 0.0), vec3f(d.xy, 0.0));
    if (crossings.x >= MISSED) {
        return MISSED;
    }
    return first_on_tube(crossings, o, d, after, 0.0, 1.0);
}

// x^2 + y^2 = z^2 for start <= z <= 1, the quadratic's roots in their stable form.
fn cone_distance(o: vec3f, d: vec3f, after: f32, start: f32) -> f32 {
    let a = dot(d.xy, d.xy) - d.z * d.z;
    let b = dot(o.xy, d.xy) - o.z * d.z;
    let c = dot(o.xy, o.xy) - o.z * o.z;
    var crossings = vec2f(MISSED);
    if (abs(a) < 1e-12 * dot(d, d)) {   // along the cone's side: one crossing
        if (b != 0.0) {
            crossings = vec2f(-0.5 * c / b, MISSED);
        }
    } else {
        let discriminant = b * b - a * c;
        if (discriminant < 0.0) {
            return MISSED;
        }
        let q = -(b + select(-1.0, 1.0, b >= 0.0) * sqrt(discriminant));
        let first = q / a;
        let second = select(c / q, first, q == 0.0);
        crossings = vec2f(min(first, second), max(first, second));
    }
    return first_on_tube(crossings, o, d, after, start, 1.0);
}

fn torus_value(u: f32, c: vec4f) -> f32 {
    return (((u + c.w) * u + c.z) * u + c.y) * u + c.x;
}

fn torus_slope(u: f32, c: vec4f) -> f32 {
    return ((4.0 * u + 3.0 * c.w) * u + 2.0 * c.z) * u + c.y;
}

// A root of u^4 + c.w u^3 + c.z u^2 + c.y u + c.x made exact by Newton's steps (a root that
// f32's Ferrari only nears), NaN where it is none.
fn polished(root: f32, c: vec4f) -> f32 {
    var u = root;
    for (var step = 0u; step < 3u; step++) {
        let slope = torus_slope(u, c);
        if (slope != 0.0) {
            u -= torus_value(u, c) / slope;
        }
    }
    return u;
}

// The root polished (polished()) where it is one beyond `nearest_allowed`, else MISSED.
fn torus_root(root: f32, c: vec4f, nearest_allowed: f32) -> f32 {
    let u = polished(root, c);
    return select(MISSED, u, u == u && u > nearest_allowed && abs(torus_value(u, c)) < 1e-3);
}

// The real roots of y^2 + p y + q (NaN where none).
fn quadratic_roots(p: f32, q: f32) -> vec2f {
    let discriminant = 0.25 * p * p - q;
    let half = sqrt(discriminant);   // (NaN below 0)
    return vec2f(-0.5 * p - half, -0.5 * p + half);
}

// Rayshade's torus (swept radius 1 about z, tube radius `tube`): the quartic of torus.c in the
// ray's distance u from where it enters the torus's bounding sphere, solved by Ferrari's
// method (its resolvent cubic by Cardano's) and each root polished.
fn torus_distance(o_raw: vec3f, d_raw: vec3f, after: f32, tube: f32) -> f32 {
    let scale = length(d_raw);
    let d = d_raw / scale;
    let bound = 1.0 + tube;
    // (scaled alike, the ray's distances are the same: those of the sphere of radius bound)
    let entry = unit_crossings(o_raw / bound, d / bound);
    if (entry.x >= MISSED || entry.y <= after * scale) {
        return MISSED;
    }
    let skip = max(entry.x, 0.0);
    let o = o_raw + skip * d;
    let g0 = dot(o, o) - 1.0 - tube * tube;
    let g2 = dot(o, d);
    // u^4 + c3 u^3 + c2 u^2 + c1 u + c0, as (c0, c1, c2, c3)
    let c = vec4f(g0 * g0 + 4.0 * (o.z * o.z - tube * tube), 4.0 * (g2 * g0 + 2.0 * o.z * d.z),
                  2.0 * (g0 + 2.0 * g2 * g2 + 2.0 * d.z * d.z), 4.0 * g2);
    // y = u + c3 / 4: y^4 + p y^2 + q y + r
    let shift = 0.25 * c.w;
    let p = c.z - 6.0 * shift * shift;
    let q = c.y - 2.0 * c.z * shift + 8.0 * shift * shift * shift;
    let r = c.x - c.y * shift + c.z * shift * shift - 3.0 * shift * shift * shift * shift;
    // the resolvent m^3 + p m^2 + (p^2/4 - r) m - q^2/8: its largest root (>= 0)
    let e = 0.25 * p * p - r;
    let depressed_p = e - p * p / 3.0;
    let depressed_q = 2.0 * p * p * p / 27.0 - p * e / 3.0 - 0.125 * q * q;
    let discriminant = 0.25 * depressed_q * depressed_q
        + depressed_p * depressed_p * depressed_p / 27.0;
    var z: f32;
    if (discriminant > 0.0) {
        let root = sqrt(discriminant);
        let first = -0.5 * depressed_q + root;
        let second = -0.5 * depressed_q - root;
        z = sign(first) * pow(abs(first), 1.0 / 3.0) + sign(second) * pow(abs(second), 1.0 / 3.0);
    } else {
        let radius = sqrt(max(-depressed_p / 3.0, 0.0));
        let cosine = select(0.0, -0.5 * depressed_q / (radius * radius * radius), radius > 0.0);
        z = 2.0 * radius * cos(acos(clamp(cosine, -1.0, 1.0)) / 3.0);
    }
    var m = max(z - p / 3.0, 0.0);
    // (the cubic's root made exact: the two quadratics below depend on it)
    for (var step = 0u; step < 2u; step++) {
        let value = ((m + p) * m + e) * m - 0.125 * q * q;
        let slope = (3.0 * m + 2.0 * p) * m + e;
        if (slope > 0.0) {
            m = max(m - value / slope, 0.0);
        }
    }
    // (the four roots in two pairs: four values, not an array, which llvmpipe would keep in
    // memory a lane at a time)
    var first: vec2f;
    var second: vec2f;
    if (m * 2.0 < 1e-12) {   // q is 0: y^4 + p y^2 + r, a quadratic in y^2
        let squares = quadratic_roots(p, r);
        first = vec2f(-1.0, 1.0) * sqrt(squares.y);
        second = vec2f(-1.0, 1.0) * sqrt(squares.x);
    } else {
        let s = sqrt(2.0 * m);
        first = quadratic_roots(-s, 0.5 * p + m + 0.5 * q / s);
        second = quadratic_roots(s, 0.5 * p + m - 0.5 * q / s);
    }
    let nearest_allowed = after * scale - skip;
    let best = min(min(torus_root(first.x - shift, c, nearest_allowed),
                       torus_root(first.y - shift, c, nearest_allowed)),
                   min(torus_root(second.x - shift, c, nearest_allowed),
                       torus_root(second.y - shift, c, nearest_allowed)));
    return select(MISSED, (best + skip) / scale, best < MISSED);
}

fn outline_corner(first: u32, corner: u32) -> vec2f {
    let pair = trace_shapes[first + corner / 2u];
    return select(pair.xy, pair.zw, (corner & 1u) == 1u);
}

// Where the ray meets the poly's plane within its outline of `count` corners (from `first`):
// the crossings of the outline's edges by a ray along x from the point, odd inside (a
// concave outline too, as Rayshade's poly.c).
fn poly_distance(o: vec3f, d: vec3f, after: f32, count: u32, first: u32) -> f32 {
    let t = flat_distance(o, d, after, MISSED);
    if (t >= MISSED) {
        return MISSED;
    }
    let at = o.xy + t * d.xy;
    var inside = false;
    var previous = outline_corner(first, count - 1u);
    for (var corner = 0u; corner < count; corner++) {
        let next = outline_corner(first, corner);
        if ((next.y > at.y) != (previous.y > at.y)
                && at.x < previous.x + (at.y - previous.y) * (next.x - previous.x)
                   / (next.y - previous.y)) {
            inside = !inside;
        }
        previous = next;
    }
    return select(MISSED, t, inside);
}

// Where the ray meets the shape beyond `after` and before `reach`, else MISSED.
fn shape_distance(shape: u32, origin: vec3f, direction: vec3f, after: f32, reach: f32) -> f32 {
    let o = into_shape(shape, origin, 1.0);
    let d = into_shape(shape, direction, 0.0);
    let form = trace_shapes[4u * shape + 3u];
    var t = MISSED;
    let kind = u32(form.x);
    if (has_kind(SPHERE) && kind == SPHERE) {
        t = sphere_distance(o, d, after);
    } else if (has_kind(BOX) && kind == BOX) {
        t = box_distance(o, d, after);
    } else if (has_kind(DISC) && kind == DISC) {
        t = flat_distance(o, d, after, 1.0);
    } else if (has_kind(CYLINDER) && kind == CYLINDER) {
        t = cylinder_distance(o, d, after);
    } else if (has_kind(CONE) && kind == CONE) {
        t = cone_distance(o, d, after, form.y);
    } else if (has_kind(TORUS) && kind == TORUS) {
        t = torus_distance(o, d, after, form.y);
    } else if (has_kind(PLANE) && kind == PLANE) {
        t = flat_distance(o, d, after, MISSED);
        t -= select(0.0, PLANE_TIE * (t + length(origin)), t < MISSED);
    } else if (has_kind(POLY) && kind == POLY) {
        t = poly_distance(o, d, after, u32(form.y), u32(form.z));
    }
    return select(MISSED, t, t > after && t < reach);
}

// The slot's (t, u, v) as triangle_distance gives it; a shape's u and v are 0.
fn slot_distance(slot: u32, origin: vec3f, direction: vec3f, after: f32, reach: f32) -> vec3f {
    if (SHAPE_KINDS != 0u) {
        let head = bvh_triangles[3u * slot];
        if (head.w == SHAPE_SLOT) {
            return vec3f(shape_distance(u32(head.x), origin, direction, after, reach), 0.0, 0.0);
        }
    }
    return triangle_distance(slot, origin, direction, after, reach);
}

// The shape's unit normal at a point on it, out of the shape (a disc's and a plane's: their
// own), in the device's coordinates: the normal in its own, turned by the inverse
// transform's transpose.
fn shape_normal(shape: u32, point: vec3f) -> vec3f {
    let p = into_shape(shape, point, 1.0);
    var n = vec3f(0.0, 0.0, 1.0);   // DISC, PLANE, POLY
    switch (u32(trace_shapes[4u * shape + 3u].x)) {
        case SPHERE: { n = p; }
        case BOX: {
            // (the face nearest the point: Rayshade's box.c compares with each bound in turn)
            let size = abs(p);
            if (size.x >= size.y && size.x >= size.z) {
                n = vec3f(sign(p.x), 0.0, 0.0);
            } else if (size.y >= size.z) {
                n = vec3f(0.0, sign(p.y), 0.0);
            } else {
                n = vec3f(0.0, 0.0, sign(p.z));
            }
        }
        case CYLINDER: { n = vec3f(p.xy, 0.0); }
        case CONE: { n = vec3f(p.xy * p.z, -dot(p.xy, p.xy)); }
        case TORUS: {
            let around = length(p.xy);
            n = vec3f(p.xy - select(vec2f(0.0), p.xy / around, around > 1e-12), p.z);
        }
        default: {}
    }
    let world = trace_shapes[4u * shape].xyz * n.x + trace_shapes[4u * shape + 1u].xyz * n.y
        + trace_shapes[4u * shape + 2u].xyz * n.z;
    return world * inverseSqrt(max(dot(world, world), 1e-30));   // (0 at a cone's apex)
}
