//! import common
// Deferred Phong's render pass carries only what its surface target keeps: the normal, and
// with object and face outputs the face. Each varying costs llvmpipe's triangle setup: with
// the point, colour and texture coordinates carried as well, 512x512 frames of the 82k-triangle
// sphere took about 12% longer.
struct SurfaceVertex {
    @builtin(position) clip: vec4f,
    @location(0) {{INTERPOLATE}} normal: vec3f,
}

struct SurfaceFaceVertex {
    @builtin(position) clip: vec4f,
    @location(0) {{INTERPOLATE}} normal: vec3f,
    @location(1) @interpolate(flat) face: u32,   // in the scene's numbering
}

@vertex
fn vs_main(@location(0) position: vec3f, @location(1) normal: vec3f) -> SurfaceVertex {
    return SurfaceVertex(to_clip(position), normal);
}

// With object and face outputs deferred Phong draws flat mode's vertices (each face's first
// corner a vertex of its own, its provoking vertex), which carry their face: flat
// interpolation hands it to every pixel of the face.
@vertex
fn vs_faces(@location(0) position: vec3f, @location(1) normal: vec3f,
            @location(2) face: u32) -> SurfaceFaceVertex {
    return SurfaceFaceVertex(to_clip(position), normal, face);
}
