//! interface lighting_bindings, default common
// What the illumination model reads: the frame, the lights, the material being lit and the
// tabulated powers, the noise's tables and the solid textures. The render pass binds them in group 0 (common.wgsl, one material at a
// dynamic offset); deferred lighting in group 1 (deferred_lighting.wgsl: a table of materials,
// `material` the pixel's, picked from it).
//! var frame
//! var lights
//! var material
//! var power_table
//! var solid_textures
//! var texture_head
