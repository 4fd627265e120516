//! A test kernel over the shader prelude: a few prelude functions evaluated at chosen inputs
//! (the `given` table), on the GPU and by their Rust twins, so that `twin_parity` can compare
//! them where a study could never reach (tail masses of 1e-15, scores beyond 9 sd).

use dispersion::kernels::Kernel;
use dispersion::sampling::dist::Descriptor;

/// A probe: record `row` is `1 + dists.len()` words, written by the WGSL function `probe(row,
/// base)` of `body` on the GPU and by `cpu(row, record)` on the CPU.
pub struct Probe<F> {
    pub name: &'static str,
    pub body: &'static str,
    pub dists: Vec<Descriptor>,
    pub given: Vec<f32>,
    /// Given values per row.
    pub per_row: usize,
    pub cpu: F,
    bytes: Vec<u8>,
}

/// The uniform, bindings and entry point of every probe; `probe` is the test's.
const FRAME: &str = "
struct Params {
    key: vec2<u32>,
    zero: u32,
    n_inputs: u32,
    base_lo: u32,
    base_hi: u32,
    count: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
    pad3: u32,
    pad4: u32,
    pad5: u32,
    pad6: u32,
    pad7: u32,
    pad8: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> dists: array<Dist>;
@group(0) @binding(2) var<storage, read_write> records: array<u32>;
@group(0) @binding(3) var<storage, read> given: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let local = gid.x + gid.y * nwg.x * 64u;
    if local >= P.count {
        return;
    }
    probe(P.base_lo + local, local * (P.n_inputs + 1u));
}
";

impl<F: Fn(&[f32], &mut [u32]) + Sync> Probe<F> {
    pub fn new(
        name: &'static str,
        body: &'static str,
        dists: Vec<Descriptor>,
        given: Vec<f32>,
        per_row: usize,
        cpu: F,
    ) -> Self {
        Self {
            name,
            body,
            bytes: bytemuck::cast_slice(&dists).to_vec(),
            dists,
            given,
            per_row,
            cpu,
        }
    }
}

impl<F: Fn(&[f32], &mut [u32]) + Sync> Kernel for Probe<F> {
    fn name(&self) -> &'static str {
        self.name
    }
    fn shader_source(&self) -> String {
        dispersion::shaders::module(&format!("{FRAME}{}", self.body))
    }
    fn record_words(&self) -> usize {
        self.dists.len() + 1
    }
    fn uniform(&self, base: u64, count: u32) -> [u32; 16] {
        let mut u = [0u32; 16];
        u[3] = self.dists.len() as u32;
        u[4] = base as u32;
        u[5] = (base >> 32) as u32;
        u[6] = count;
        u
    }
    fn storage(&self) -> &[u8] {
        &self.bytes
    }
    fn design(&self) -> &[u32] {
        &[0; dispersion::sampling::design::HEADER]
    }
    fn given(&self) -> &[f32] {
        &self.given
    }
    fn samples(&self) -> u64 {
        (self.given.len() / self.per_row) as u64
    }
    fn eval_cpu(&self, index: u64, out: &mut [u32]) {
        let row = index as usize * self.per_row;
        (self.cpu)(&self.given[row..row + self.per_row], out);
    }
    fn eval_cpu_columns(&self, first: u64, cols: &mut [u32]) {
        let words = self.record_words();
        let n = cols.len() / words;
        let mut rec = vec![0u32; words];
        for j in 0..n {
            self.eval_cpu(first + j as u64, &mut rec);
            for (w, v) in rec.iter().enumerate() {
                cols[w * n + j] = *v;
            }
        }
    }
}
