//! import physical
// The directional albedo of the physical model: for each view angle and roughness of a grid,
// the light a surface reflects of a uniform unit radiance from the whole hemisphere above it,
// (1/pi) * integral of physical_term() over the light's directions (sin(theta) dtheta dphi,
// midpoints). 1 would be all of it: the white furnace test asks that nothing exceed it.
{{STRUCTS}}

struct Albedo {
    n: vec4f,          // the surface's complex index n + ik per channel
    k: vec4f,          // w: 1 for a conductor
    diffuse: vec4f,    // Kd * Cd
    counts: vec4u,     // view angles, roughnesses, theta steps, phi steps
}

@group({{albedo}}) @binding({{albedo.albedo}}) var<uniform> albedo: Albedo;
@group({{albedo}}) @binding({{albedo.view_angles}}) var<storage, read> view_angles: array<f32>;   // radians from the normal
@group({{albedo}}) @binding({{albedo.roughnesses}}) var<storage, read> roughnesses: array<f32>;
@group({{albedo}}) @binding({{albedo.reflected}}) var<storage, read_write> reflected: array<vec4f>;
var<private> material: Material;

@compute @workgroup_size(8, 8)
fn directional_albedo(@builtin(global_invocation_id) id: vec3u) {
    let views = albedo.counts.x;
    if (id.x >= views || id.y >= albedo.counts.y) {
        return;
    }
    material = Material(vec4f(0.0), albedo.diffuse, vec4f(0.0), vec4f(0.0), vec4f(0.0),
                        vec4f(albedo.n.xyz, roughnesses[id.y]), albedo.k, vec4f(0.0),
                        vec4f(0.0));
    let theta_view = view_angles[id.x];
    let view = vec3f(sin(theta_view), 0.0, cos(theta_view));
    let normal = vec3f(0.0, 0.0, 1.0);
    let theta_steps = albedo.counts.z;
    let phi_steps = albedo.counts.w;
    var total = vec3f(0.0);
    for (var i = 0u; i < theta_steps; i++) {
        let theta = (f32(i) + 0.5) / f32(theta_steps) * 0.5 * PI;
        var ring = vec3f(0.0);
        for (var j = 0u; j < phi_steps; j++) {
            let phi = (f32(j) + 0.5) / f32(phi_steps) * 2.0 * PI;
            let to_light = vec3f(sin(theta) * cos(phi), sin(theta) * sin(phi), cos(theta));
            ring += physical_term(cos(theta), normal, to_light, view, albedo.diffuse.rgb);
        }
        total += ring * sin(theta);
    }
    let cell = (0.5 * PI / f32(theta_steps)) * (2.0 * PI / f32(phi_steps));
    reflected[id.y * views + id.x] = vec4f(total * cell / PI, 0.0);
}
