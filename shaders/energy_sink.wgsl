// energy_sink.wgsl: one invocation per sample: sampling, the groups (Eqs. 1-4, 22), the
// energy-sink quantities (Eqs. 5-8, 27, 29) and the limit states. Twin of
// src/kernels/energy_sink.rs (same functions, same order of operations).

struct Params {
    key: vec2<u32>,
    zero: u32,
    n_inputs: u32,
    base_lo: u32,
    base_hi: u32,
    count: u32,
    form: u32,
    t0: f32,
    t_max: f32,
    allow_r: u32,
    record_words: u32,
    stream: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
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
    let lo = P.base_lo + local;
    let hi = P.base_hi + select(0u, 1u, lo < local);
    var x: array<f32, 13>;
    var block = 0xFFFFFFFFu;
    var words = vec4<u32>(0u);
    for (var i = 0u; i < P.n_inputs; i++) {
        let d = dists[i];
        if d.kind == 6u {
            // Batch runs have fewer than 2^32 rows: the low index word is the row.
            x[i] = given[lo * P.n_inputs + d.slot];
            continue;
        }
        let b = d.slot / 4u;
        if b != block {
            words = philox_words(P.key, lo, hi, b, P.stream);
            block = b;
        }
        x[i] = dist_sample(d, u01(words[d.slot % 4u]));
    }
    var bad = 0u;
    var g: Groups;
    if P.form == 0u {
        g = given_groups(x, P.allow_r, &bad);
    } else {
        g = physical_groups(x, P.form, P.allow_r, &bad);
    }
    let rw = div(1.0, g.omega);
    let sr = energy_sink(g, mul(P.t0, g.omega));
    let t = mul(sr.t_tau, rw);
    let k_min = mul(mul(mul(sr.sigma_min, g.j), g.omega), g.omega);
    let stable = sr.eq6 > 0.0;
    var fl = bad | unrealizable(g) | bit(stable, 0u) | bit(sr.eq6 == 0.0, 1u) | bit(!stable, 2u);
    fl = fl | bit(P.t_max > 0.0 && !(t > 0.0 && t < P.t_max), 3u);
    let base = local * P.record_words;
    let n = P.n_inputs;
    for (var i = 0u; i < n; i++) {
        records[base + i] = bitcast<u32>(x[i]);
    }
    records[base + n] = bitcast<u32>(canonical(g.alpha));
    records[base + n + 1u] = bitcast<u32>(canonical(g.beta1));
    records[base + n + 2u] = bitcast<u32>(canonical(g.beta2));
    records[base + n + 3u] = bitcast<u32>(canonical(g.rho));
    records[base + n + 4u] = bitcast<u32>(canonical(g.sigma));
    records[base + n + 5u] = bitcast<u32>(canonical(g.eta));
    records[base + n + 6u] = bitcast<u32>(canonical(g.gamma));
    records[base + n + 7u] = bitcast<u32>(canonical(g.r));
    records[base + n + 8u] = bitcast<u32>(canonical(sr.lambda));
    records[base + n + 9u] = bitcast<u32>(canonical(sr.cap_lambda));
    records[base + n + 10u] = bitcast<u32>(canonical(sr.t_tau));
    records[base + n + 11u] = bitcast<u32>(canonical(t));
    records[base + n + 12u] = bitcast<u32>(canonical(mul(sr.t_abs_min, rw)));
    records[base + n + 13u] = bitcast<u32>(canonical(mul(sr.p, rw)));
    records[base + n + 14u] = bitcast<u32>(canonical(sr.dissipation));
    records[base + n + 15u] = bitcast<u32>(canonical(sr.sigma_min));
    records[base + n + 16u] = bitcast<u32>(canonical(k_min));
    records[base + n + 17u] = fl;
}
