//! import common, illumination, surface_vertex, surface_texel
// Deferred Phong shading: the render pass only leaves each pixel's unit normal and its
// object's index (kept in its material's ambient.w) in the surface target (surface_texel.wgsl),
// and its depth;
// deferred_lighting.wgsl lights each pixel once in the output pass, however many small
// triangles the rasteriser shaded along their edges to cover it.
fn shade(vertex: SurfaceVertex, is_front: bool) -> vec4u {
    return surface_texel(facing(vertex.normal, is_front), u32(material.ambient.w));
}

// With object and face outputs the index is the face instead (see surface_faces.wgsl).
@fragment
fn fs_faces(vertex: SurfaceFaceVertex, @builtin(front_facing) is_front: bool
            ) -> @location(0) vec4u {
    return surface_texel(facing(vertex.normal, is_front), vertex.face);
}
