//! import normalise, deferred_lighting, pixel_runs, surface_ids
// Deferred lighting lights only the runs of a row (WORKGROUP_SIZE pixels each) that something
// covers: llvmpipe runs a branch's body for every lane whether any takes it or not, so the
// background is not lit and then dropped but never dispatched. find_covered_runs lists the
// covered runs and paints the others' background, size_runs_dispatch turns their count into
// an indirect dispatch (copied into a buffer of its own, which a dispatch cannot both read
// its size from and bind), and light_runs lights one listed run a workgroup into the pixels.
// For frame normalisation, which needs the peak before it encodes, colour_runs lights the
// runs into the lit colours instead (deferred_lighting.wgsl), finding the peak as it goes, and
// encode_runs encodes them into the pixels: the background is never read again.
struct CoveredRuns {
    count: atomic<u32>,
    // light_runs' dispatch: x * y workgroups, at least the count, at most 65535 a side
    x: u32,
    y: u32,
    z: u32,
    runs: array<u32>,   // y * runs_per_row + the run's index in its row
}

@group({{output}}) @binding({{output.covered_runs}}) var<storage, read_write> covered: CoveredRuns;
// Every run listed, drawn or not: the trace mode's rays from the eye may meet an exact shape
// where the raster pass drew nothing (its tessellation lies inside the shape's rim).
override EVERY_RUN: bool = false;

fn runs_per_row() -> u32 {
    return (output.width + WORKGROUP_SIZE - 1u) / WORKGROUP_SIZE;
}

// The pixels (x, y) of a run (of a tile's runs, row by row): x from its first to past its
// last, and y.
fn run_span(run: u32) -> vec3u {
    let row_runs = runs_per_row();
    let first = (run % row_runs) * WORKGROUP_SIZE;
    return vec3u(first, min(first + WORKGROUP_SIZE, output.width), run / row_runs);
}

// Whether the run lies in the screen rectangle round what is drawn (frame.drawn): those
// outside hold background only, and are painted without reading their depths.
fn within_drawn(span: vec3u) -> bool {
    return span.z >= frame.drawn.y && span.z < frame.drawn.w && span.x < frame.drawn.z
        && span.y > frame.drawn.x;
}

// The nearest depths (0, the clear value, where nothing is drawn) of the runs `top` and the
// one below it, gathered 2 x 2 pixels at a time: for each 4 depths textureGather reads,
// textureLoad took 2.3 times as long (a 1024x1024 depth texture scanned, llvmpipe).
fn nearest_depths(top: vec3u) -> vec2f {
    var nearest = vec4f(0.0);
    if (within_drawn(top) || within_drawn(top + vec3u(0u, 0u, 1u))) {
        let size = vec2f(textureDimensions(depth));
        for (var x = top.x; x < top.y; x += 2u) {
            // the 2 x 2 texels round the corner they share (the last row and column clamped)
            nearest = max(nearest, textureGather(depth, edge_clamped,
                                                 (vec2f(f32(x), f32(top.z)) + 1.0) / size));
        }
    }
    // (gather's w and z are the top row's, x and y the bottom's)
    return vec2f(max(nearest.w, nearest.z), max(nearest.x, nearest.y));
}

// The run listed where anything is drawn in it, its background painted where not.
fn list_or_paint(span: vec3u, nearest: f32) {
    if (span.z >= output.height) {
        return;   // (below the tile's last row)
    }
    if (EVERY_RUN || (nearest > 0.0 && within_drawn(span))) {
        covered.runs[atomicAdd(&covered.count, 1u)] = span.z * runs_per_row()
            + span.x / WORKGROUP_SIZE;
        return;
    }
    let row = span.z * output.width;
    // (pixel_words.wgsl, or pixel_quads.wgsl where rows are whole quads)
    paint_pixels(row + span.x, row + span.y, encode(output.background.rgb));
    for (var x = span.x; x < span.y; x++) {
        record_attributes(vec2u(x, span.z), 0u, vec2u(0u), 0.0);   // (where faces are kept)
    }
}

// One invocation to a run and the one below it.
@compute @workgroup_size(WORKGROUP_SIZE)
fn find_covered_runs(@builtin(global_invocation_id) id: vec3u) {
    let pair = run_span(id.x);
    let top = vec3u(pair.xy, 2u * pair.z);
    if (top.z >= output.height) {
        return;
    }
    let nearest = nearest_depths(top);
    list_or_paint(top, nearest.x);
    list_or_paint(top + vec3u(0u, 0u, 1u), nearest.y);
}

@compute @workgroup_size(1)
fn size_runs_dispatch() {
    let count = atomicLoad(&covered.count);
    let rows = max((count + 65534u) / 65535u, 1u);
    covered.x = (count + rows - 1u) / rows;
    covered.y = rows;
    covered.z = 1u;
}

// The listed run of a workgroup of light_runs' or colour_runs' dispatch: the last run again
// where x * y overshoots the count (light_runs writes those pixels twice alike).
fn listed_index(group: vec3u) -> u32 {
    return group.y * covered.x + group.x;
}

// The pixel of the listed run that a workgroup and its invocation light.
fn listed_pixel(group: vec3u, local: vec3u) -> vec2u {
    let span = run_span(covered.runs[min(listed_index(group), atomicLoad(&covered.count) - 1u)]);
    return vec2u(span.x + local.x, span.z);
}

// PIXELS_PER_INVOCATION pixels of the run an invocation, WORKGROUP_SIZE /
// PIXELS_PER_INVOCATION apart, in straight code written out by wgshade/gpu/pipelines.py
// (lighting_calls): in a loop llvmpipe would read the model's uniforms lane by lane.
fn lighting_stride() -> vec2u {
    return vec2u(WORKGROUP_SIZE / PIXELS_PER_INVOCATION, 0u);
}

@compute @workgroup_size(WORKGROUP_SIZE / PIXELS_PER_INVOCATION)
fn light_runs(@builtin(workgroup_id) group: vec3u,
              @builtin(local_invocation_id) local: vec3u) {
    let divisor = peak_divisor();
    let first = listed_pixel(group, local);
    let stride = lighting_stride();
    {{LIGHT_RUNS_PIXELS}}
}

@compute @workgroup_size(WORKGROUP_SIZE / PIXELS_PER_INVOCATION)
fn colour_runs(@builtin(workgroup_id) group: vec3u,
               @builtin(local_invocation_id) local: vec3u) {
    // (a repeated run is not added twice to the trace mode's sums of groups of lights)
    let repeated = listed_index(group) >= atomicLoad(&covered.count);
    let first = listed_pixel(group, local);
    let stride = lighting_stride();
    {{COLOUR_RUNS_PIXELS}}
}

// 8 invocations a run, 8 of its pixels each, the run found once: with an invocation a pixel
// and the run found for each, this took 6.5 ms of a 1024x1024 frame, against 5.1 (pass
// timestamps).
@compute @workgroup_size(8)
fn encode_runs(@builtin(workgroup_id) group: vec3u,
               @builtin(local_invocation_id) local: vec3u) {
    let first = listed_pixel(group, local);
    encode_lit_pixels(first - vec2u(local.x, 0u), local.x, peak_divisor());
}
