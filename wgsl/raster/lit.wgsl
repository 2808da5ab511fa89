//! interface lit, default lit_colour
// Flat and Gouraud shading's lit vertex: what the vertex stage leaves (the lit colours of the
// surface's two sides) and how the fragment stage shades it. lit_colour.wgsl interpolates the
// colours alone; lit_texture.wgsl, where a texture is drawn, also the texture coordinates and
// the light a black surface would reflect, to add the texture's colour per pixel.
//! struct LitVertex
//! fn shade(vertex: LitVertex, is_front: bool) -> vec4f
//! fn lit_texture(out: ptr<function, LitVertex>, point: vec3f, normal: vec3f, vertex: u32)
