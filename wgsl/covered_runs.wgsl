// Deferred lighting lights only the runs of a row (WORKGROUP_SIZE pixels each) that something
// covers: llvmpipe runs a branch's body for every lane whether any takes it or not, so the
// background is not lit and then dropped but never dispatched. find_covered_runs lists the
// covered runs and paints the others' background, size_runs_dispatch turns their count into
// an indirect dispatch (copied into a buffer of its own, which a dispatch cannot both read
// its size from and bind), and light_runs lights one listed run a workgroup.
struct CoveredRuns {
    count: atomic<u32>,
    // light_runs' dispatch: x * y workgroups, at least the count, at most 65535 a side
    x: u32,
    y: u32,
    z: u32,
    runs: array<u32>,   // y * runs_per_row + the run's index in its row
}

@group(0) @binding(7) var<storage, read_write> covered: CoveredRuns;

fn runs_per_row() -> u32 {
    return (output.width + WORKGROUP_SIZE - 1u) / WORKGROUP_SIZE;
}

// One invocation a run: any drawn pixel (depth above its clear value 0) makes it covered.
@compute @workgroup_size(WORKGROUP_SIZE)
fn find_covered_runs(@builtin(global_invocation_id) id: vec3u) {
    let row_runs = runs_per_row();
    let run = id.x;
    if (run >= row_runs * output.height) {
        return;
    }
    let y = run / row_runs;
    let first = (run % row_runs) * WORKGROUP_SIZE;
    let end = min(first + WORKGROUP_SIZE, output.width);
    var drawn = false;
    for (var x = first; x < end; x++) {
        drawn = drawn || textureLoad(depth, vec2u(x, y), 0) > 0.0;
    }
    if (drawn) {
        covered.runs[atomicAdd(&covered.count, 1u)] = run;
        return;
    }
    let background = encode(output.background.rgb);
    for (var x = first; x < end; x++) {
        pixels[y * output.width + x] = background;
        record_attributes(vec2u(x, y), 0.0, vec2u(0u), 0.0);
    }
}

@compute @workgroup_size(1)
fn size_runs_dispatch() {
    let count = atomicLoad(&covered.count);
    let rows = max((count + 65534u) / 65535u, 1u);
    covered.x = (count + rows - 1u) / rows;
    covered.y = rows;
    covered.z = 1u;
}

// A workgroup lights one covered run (the last one again where x * y overshoots the count:
// the same pixels written twice alike).
@compute @workgroup_size(WORKGROUP_SIZE)
fn light_runs(@builtin(workgroup_id) group: vec3u,
              @builtin(local_invocation_id) local: vec3u) {
    let listed = min(group.y * covered.x + group.x, atomicLoad(&covered.count) - 1u);
    let run = covered.runs[listed];
    let row_runs = runs_per_row();
    write_pixel(vec2u((run % row_runs) * WORKGROUP_SIZE + local.x, run / row_runs),
                peak_divisor());
}
