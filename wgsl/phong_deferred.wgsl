// Deferred Phong shading: the render pass only leaves each pixel's unit normal and its
// object's index in the surface target, and its depth; deferred_lighting.wgsl lights each
// pixel once in the output pass, however many small triangles the rasteriser shaded along
// their edges to cover it.
// With object and face outputs w is the face instead (see surface_faces.wgsl).
override SURFACE_FACES: bool = false;

fn shade(vertex: PhongVertex, is_front: bool) -> vec4f {
    return vec4f(facing_normal(vertex, is_front),
                 select(f32(vertex.object_index), f32(vertex.face), SURFACE_FACES));
}
