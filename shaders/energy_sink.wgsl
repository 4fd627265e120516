// energy_sink.wgsl: one invocation per sample: sampling, the groups of the dual-spin model
// (Eqs. 1-4, 22), the validity and realizability bits, the energy-sink quantities (Eqs. 5-8, 27,
// 29) and the limit states. Twin of src/kernels/energy_sink.rs (same functions, same order of
// operations). The cubic module shares the functions above ENTRY_POINT (WGSL has no imports:
// src/kernels/energy_sink.rs `functions`).

struct Groups {
    alpha: f32,
    beta1: f32,
    beta2: f32,
    rho: f32,
    sigma: f32,
    eta: f32,
    gamma: f32,
    r: f32,
    omega: f32,
    j: f32,
}

fn bit(cond: bool, shift: u32) -> u32 {
    return select(0u, 1u << shift, cond);
}

fn physical_groups(x: array<f32, 13>, form: u32, allow_r: u32, bad: ptr<function, u32>) -> Groups {
    let x1 = x[0]; let x2 = x[1]; let b1 = x[2]; let b2 = x[3]; let ma = x[4]; let mb = x[5];
    let a = x[6]; let b = x[7]; let k = x[8]; let c = x[9]; let s = x[10]; let omega = x[11];
    let r = x[12];
    // Eqs. 1-3 and 22: the groups of a physical design (gamma = M a b / J).
    let m = div(mul(ma, mb), ma + mb);
    let ab = a + b;
    let mab2 = mul(mul(m, ab), ab);
    let ij = form == 2u;
    let a1 = select(x1, x1 - b1, ij);
    let a2 = select(x2, x2 - b2 - mab2, ij);
    let i_sys = a1 + b1;
    let j = select(a2 + b2 + mab2, x2, ij);
    let rj = div(1.0, j);
    var g: Groups;
    g.alpha = mul(i_sys, rj);
    g.beta1 = mul(b1, rj);
    g.beta2 = mul(mad(mul(m, b), ab, b2), rj);
    g.rho = div(s, omega);
    g.sigma = div(k, mul(mul(j, omega), omega));
    g.eta = div(c, mul(j, omega));
    g.gamma = mul(mul(mul(m, a), b), rj);
    g.r = r;
    g.omega = omega;
    g.j = j;
    let sh = 8u;
    *bad = bit(!(omega > 0.0), sh + 5u)
        | bit(allow_r == 0u && !(r >= 0.0 && r <= 1.0), sh + 6u)
        | bit(!(ma > 0.0 && mb > 0.0), sh + 7u)
        | bit(!(a1 > 0.0 && a2 > 0.0 && b1 > 0.0 && b2 > 0.0), sh + 8u)
        | bit(!(a >= 0.0 && b >= 0.0), sh + 9u)
        | bit(!(a1 <= 2.0 * a2), sh + 10u)
        | bit(!(b1 <= 2.0 * b2), sh + 11u)
        | bit(!(k >= 0.0 && c >= 0.0), sh + 12u);
    return g;
}

fn given_groups(x: array<f32, 13>, allow_r: u32, bad: ptr<function, u32>) -> Groups {
    var g: Groups;
    g.alpha = x[0];
    g.beta1 = x[1];
    g.beta2 = x[2];
    g.rho = x[3];
    g.sigma = x[4];
    g.eta = x[5];
    g.r = x[6];
    g.omega = x[7];
    g.gamma = x[8];
    g.j = 1.0;
    let sh = 8u;
    *bad = bit(!(g.beta1 > 0.0), sh)
        | bit(!(g.alpha > g.beta1), sh + 1u)
        | bit(!(g.beta2 > 0.0 && g.beta2 < 1.0), sh + 2u)
        | bit(!(g.sigma >= 0.0), sh + 3u)
        | bit(!(g.eta >= 0.0), sh + 4u)
        | bit(!(g.omega > 0.0), sh + 5u)
        | bit(allow_r == 0u && !(g.r >= 0.0 && g.r <= 1.0), sh + 6u)
        | bit(!(g.gamma >= 0.0), sh + 13u);
    return g;
}

fn unrealizable(g: Groups) -> u32 {
    let sh = 24u;
    let bg = g.beta2 - g.gamma;
    return bit(!(g.beta1 <= 2.0 * bg), sh)
        | bit(!(g.alpha - g.beta1 <= 2.0 * (1.0 - g.beta2 - g.gamma)), sh + 1u)
        | bit(!(g.gamma < mul(g.beta2, 1.0 - g.beta2)), sh + 2u);
}

struct SinkResult {
    lambda: f32,
    cap_lambda: f32,
    t_tau: f32,
    t_abs_min: f32,
    p: f32,
    dissipation: f32,
    sigma_min: f32,
    eq6: f32,
    decay_tau: f32,
}

fn energy_sink(g: Groups, t0_tau: f32) -> SinkResult {
    var o: SinkResult;
    // Eq. 4: lambda, the coning rate of the rigid spacecraft.
    let lambda = mad(g.rho, g.alpha - 1.0, g.beta1) - g.r;
    // Eq. 2c: Lambda, the bending excitation.
    let cap_lambda = mad(g.rho, mad(g.alpha, g.beta2, -g.beta1), mul(g.beta1, g.beta2 - 1.0));
    let h1 = mad(g.alpha, g.rho, g.beta1);
    // Eq. 6: stable when (alpha rho + beta1) lambda > 0.
    let eq6 = mul(h1, lambda);
    let lam2 = mul(cap_lambda, cap_lambda);
    let le = mul(lambda, g.eta);
    // Eq. 5: T = (sigma^2 + lambda^2 eta^2) / (Lambda^2 eta (alpha rho + beta1) lambda).
    let num = mad(g.sigma, g.sigma, mul(le, le));
    let den = mul(mul(lam2, g.eta), eq6);
    let inf_signed = select(f32_inf(), -f32_inf(), eq6 < 0.0);
    o.t_tau = select(div(num, den), inf_signed, den == 0.0);
    o.decay_tau = select(div(den, num), 0.0, den == 0.0);
    // Eq. 8: |T|min = 2 sigma / (Lambda^2 |alpha rho + beta1|).
    let tmin_den = mul(lam2, abs(h1));
    o.t_abs_min = select(div(2.0 * g.sigma, tmin_den), f32_inf(), tmin_den == 0.0);
    // Eq. 27: P = 2 pi / |lambda|.
    o.p = select(div(TAU, abs(lambda)), f32_inf(), lambda == 0.0);
    // Eq. 29 divided by J Omega^3 xi^2; zero excitation or damping dissipates nothing.
    let diss_num = mul(mul(g.eta, mul(lambda, lambda)), lam2);
    o.dissipation = select(div(diss_num, num), 0.0, diss_num == 0.0);
    // The stiffness guideline: Eq. 8 solved for sigma at |T|min = T0.
    o.sigma_min = mul(0.5 * lam2, abs(mul(t0_tau, h1)));
    o.lambda = lambda;
    o.cap_lambda = cap_lambda;
    o.eq6 = eq6;
    return o;
}

// The uniform and bindings of both dual-spin kernels (layout: EnergySinkKernel::uniform).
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

// What a kernel builds on after the energy-sink words of a record.
struct SinkRecord {
    g: Groups,
    sr: SinkResult,
    rw: f32,
    fl: u32,
    // Index of the first record word after the energy-sink words.
    next: u32,
}

// Sample `local` of the dispatch: its inputs, groups, energy-sink quantities and flag word,
// written as the first n_inputs + 19 words of its record (twin of `eval` in
// src/kernels/energy_sink.rs).
fn sink_record(local: u32) -> SinkRecord {
    let lo = P.base_lo + local;
    let hi = P.base_hi + select(0u, 1u, lo < local);
    var x: array<f32, 13>;
    var z: array<f32, 16>;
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
        let v = draw_input(d, words, P.key, lo, hi, P.stream);
        if d.row == 0u {
            x[i] = v;
        } else {
            z[d.row - 1u] = v;
        }
    }
    // The correlated inputs, once every score is drawn (the copula's records follow the inputs).
    for (var i = 0u; i < P.n_inputs; i++) {
        let d = dists[i];
        if d.row != 0u {
            let r = P.n_inputs + 2u * (d.row - 1u);
            x[i] = correlated_input(d, z, dists[r], dists[r + 1u]);
        }
    }
    var bad = 0u;
    var g: Groups;
    if P.form == 0u {
        g = given_groups(x, P.allow_r, &bad);
    } else {
        g = physical_groups(x, P.form, P.allow_r, &bad);
    }
    // Rule 14: the inputs and groups are zero or f32 normal numbers.
    var in_range = true;
    for (var i = 0u; i < 13u; i++) {
        in_range = in_range && normal_or_zero(x[i]);
    }
    in_range = in_range && normal_or_zero(g.alpha) && normal_or_zero(g.beta1)
        && normal_or_zero(g.beta2) && normal_or_zero(g.rho) && normal_or_zero(g.sigma)
        && normal_or_zero(g.eta) && normal_or_zero(g.gamma) && normal_or_zero(g.r)
        && normal_or_zero(g.omega) && normal_or_zero(g.j);
    bad = bad | bit(!in_range, 8u + 14u);
    let rw = div(1.0, g.omega);
    let sr = energy_sink(g, mul(P.t0, g.omega));
    let t = mul(sr.t_tau, rw);
    let k_min = mul(mul(mul(sr.sigma_min, g.j), g.omega), g.omega);
    let stable = sr.eq6 > 0.0;
    var fl = bad | unrealizable(g) | bit(stable, 0u) | bit(sr.eq6 == 0.0, 1u) | bit(!stable, 2u);
    fl = fl | bit(P.t_max > 0.0 && !(t > 0.0 && t < P.t_max), 3u);
    // Rule 15: a limit-state output that is not a number.
    fl = fl | bit(!(finite(sr.eq6) && !is_nan(t)), 8u + 15u);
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
    records[base + n + 17u] = bitcast<u32>(canonical(mul(sr.decay_tau, g.omega)));
    records[base + n + 18u] = fl;
    return SinkRecord(g, sr, rw, fl, base + n + 19u);
}

// ---- ENTRY_POINT: the energy_sink module only ----

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let local = gid.x + gid.y * nwg.x * 64u;
    if local >= P.count {
        return;
    }
    _ = sink_record(local);
}
