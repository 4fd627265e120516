// energy_sink.wgsl: one invocation per sample: sampling, the groups (Eqs. 1-4, 22), the
// energy-sink quantities (Eqs. 5-8, 27, 29) and the limit states. Twin of
// src/kernels/energy_sink.rs (same functions, same order of operations).

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let local = gid.x + gid.y * nwg.x * 64u;
    if local >= P.count {
        return;
    }
    _ = sink_record(local);
}
