// penetration.wgsl: one invocation per sample: sampling, locking state, cavity-expansion
// coefficients, shallow and deep phases, terminal depth and limit states of the rigid sphere
// (design/penetration.md). Twin of src/kernels/penetration/mod.rs (same functions, same order
// of operations); the PEN_* constants are generated from src/kernels/penetration/layout.rs as
// exact hex floats.
//
// Loop budget (lavapipe exits loops silently after 65 535 iterations per invocation): at most
// 4 + 8 + 64 (projected) or 256 + 64 (cosine) iterations; every other loop-like sum is unrolled.

struct Params {
    key: vec2<u32>,
    zero: u32,
    n_inputs: u32,
    base_lo: u32,
    base_hi: u32,
    count: u32,
    record_words: u32,
    stream: u32,
    locking: u32,
    force: u32,
    added_mass: u32,
    eps_given: f32,
    h: f32,
    h_perforation: f32,
    h_spall: f32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> dists: array<Dist>;
@group(0) @binding(2) var<storage, read_write> records: array<u32>;
@group(0) @binding(3) var<storage, read> given: array<f32>;

// ---- Functions the exact op set lacks ----

fn positive(x: f32) -> bool {
    return x > 0.0 && finite(x);
}

fn non_negative(x: f32) -> bool {
    return x >= 0.0 && finite(x);
}

fn bit(cond: bool, shift: u32) -> u32 {
    return select(0u, 1u << shift, cond);
}

fn expm1_e(x: f32) -> f32 {
    var p = PEN_INV_FACT9;
    p = mad(p, x, PEN_INV_FACT8);
    p = mad(p, x, EXP_P7);
    p = mad(p, x, EXP_P6);
    p = mad(p, x, EXP_P5);
    p = mad(p, x, EXP_P4);
    p = mad(p, x, EXP_P3);
    p = mad(p, x, 0.5);
    let small = mad(mul(p, x), x, x);
    let large = exp_e(x) - 1.0;
    return select(large, small, abs(x) <= 0.5);
}

// An opaque copy: the runtime-zero XOR hides the value's origin, so no compiler can rewrite
// (1 + x) - 1 as x or (1 + x) == 1 as x == 0.
fn keep(x: f32) -> f32 {
    return bitcast<f32>(bitcast<u32>(x) ^ P.zero);
}

fn log1p_e(x: f32) -> f32 {
    let u = keep(1.0 + x);
    let corrected = mul(ln_e(u), div(x, u - 1.0));
    return select(corrected, x, u == 1.0);
}

fn cbrt_e(x: f32) -> f32 {
    let tiny = x < PEN_TWO_M90;
    let xs = select(x, mul(x, PEN_TWO_P90), tiny);
    // bits / 3 as the high word of bits * 0xAAAAAAAB, shifted by one (exact for every u32).
    var y = bitcast<f32>(0x54A21D2Au - (mulhilo(bitcast<u32>(xs), 0xAAAAAAABu).x >> 1u));
    for (var i = 0u; i < 4u; i++) {
        let y3 = mul(mul(y, y), y);
        y = mul(y, mul(mad(-xs, y3, 4.0), PEN_THIRD));
    }
    let y2 = mul(y, y);
    let c0 = mul(xs, y2);
    let r = mad(-mul(c0, c0), c0, xs);
    var c = mad(mul(r, y2), PEN_THIRD, c0);
    c = select(c, mul(c, PEN_TWO_M30), tiny);
    return select(c, 0.0, x == 0.0);
}

fn li2_series(x: f32) -> f32 {
    var acc = PEN_LI2_C20;
    acc = mad(acc, x, PEN_LI2_C19);
    acc = mad(acc, x, PEN_LI2_C18);
    acc = mad(acc, x, PEN_LI2_C17);
    acc = mad(acc, x, PEN_LI2_C16);
    acc = mad(acc, x, PEN_LI2_C15);
    acc = mad(acc, x, PEN_LI2_C14);
    acc = mad(acc, x, PEN_LI2_C13);
    acc = mad(acc, x, PEN_LI2_C12);
    acc = mad(acc, x, PEN_LI2_C11);
    acc = mad(acc, x, PEN_LI2_C10);
    acc = mad(acc, x, PEN_LI2_C9);
    acc = mad(acc, x, PEN_LI2_C8);
    acc = mad(acc, x, PEN_LI2_C7);
    acc = mad(acc, x, PEN_LI2_C6);
    acc = mad(acc, x, PEN_LI2_C5);
    acc = mad(acc, x, PEN_LI2_C4);
    acc = mad(acc, x, PEN_LI2_C3);
    acc = mad(acc, x, PEN_LI2_C2);
    acc = mad(acc, x, PEN_LI2_C1);
    return mul(acc, x);
}

fn li2_reflected(x: f32) -> f32 {
    let y = 1.0 - x;
    return mad(ln_e(x), ln_e(y), li2_series(y));
}

fn li2(x: f32) -> f32 {
    if x <= 0.5 {
        return li2_series(x);
    }
    return PEN_PI2_6 - li2_reflected(x);
}

fn li2_complement(x: f32) -> f32 {
    if x <= 0.5 {
        return PEN_PI2_6 - li2_series(x);
    }
    return li2_reflected(x);
}

// ---- Model steps (design §0, in the order of §6) ----

fn impedance_match(rho: f32, c0: f32, s: f32, rho_p: f32, c0p: f32, sp: f32, v: f32) -> f32 {
    // §0 step 1 (§3): the planar impedance match u_p = 2c/(b + √(b^2 + 4ac)).
    let rps = mul(rho_p, sp);
    let a = mad(rho, s, -rps);
    let b = mad(rps + rps, v, mad(rho, c0, mul(rho_p, c0p)));
    let c = mul(mul(rho_p, v), mad(sp, v, c0p));
    var disc = mad(b, b, mul(4.0 * a, c));
    disc = select(disc, 0.0, disc < 0.0);
    return div(2.0 * c, b + sqrt_e(disc));
}

fn sphere_particle_velocity(c0: f32, s: f32, v: f32) -> f32 {
    // §3, option sphere: Newton on S lam^3 + (C0/V) lam - 1 = 0, then u_p = lam^2 V.
    let q = div(c0, v);
    let start = div(v, c0);
    var lam = select(1.0, start, start < 1.0);
    for (var i = 0u; i < 8u; i++) {
        let l2 = mul(lam, lam);
        let g = mad(mul(s, l2), lam, mad(q, lam, -1.0));
        let dg = mad(3.0 * s, l2, q);
        lam = lam - div(g, dg);
    }
    return mul(mul(lam, lam), v);
}

struct Inputs {
    d: f32,
    rho_p: f32,
    rho: f32,
    y: f32,
    e: f32,
    et: f32,
    c0: f32,
    s: f32,
    c0p: f32,
    sp: f32,
    v: f32,
    g: f32,
}

// (u_p, eps_l); u_p is NaN for the modes that do not use the Hugoniot.
fn locking_state(x: Inputs) -> vec2<f32> {
    let mode = P.locking;
    var u_p = f32_nan();
    var eps = 0.0;
    if mode == 0u || mode == 1u || mode == 2u {
        u_p = x.v;
        if mode == 0u {
            u_p = impedance_match(x.rho, x.c0, x.s, x.rho_p, x.c0p, x.sp, x.v);
        }
        if mode == 2u {
            u_p = sphere_particle_velocity(x.c0, x.s, x.v);
        }
        // §0 step 2 (§3): eps_l = u_p/(C0 + S u_p).
        eps = div(u_p, mad(x.s, u_p, x.c0));
    }
    if mode == 4u {
        eps = P.eps_given;
    }
    return vec2<f32>(u_p, eps);
}

struct Cavity {
    lam: f32,
    b1: f32,
    b2: f32,
    x_b: f32,
    p_s: f32,
}

fn plastic_shell(x: f32, y: f32, et: f32) -> f32 {
    // §4.5: (2Y/3) ln(1/x) + (4Et/9) (pi^2/6 - Li2(x)).
    return mad(mul(y, PEN_TWO_THIRDS), -ln_e(x), mul(mul(et, PEN_FOUR_NINTHS), li2_complement(x)));
}

fn static_pressure(eps: f32, x_b: f32, y: f32, g: f32, et: f32) -> f32 {
    // §0 step 4 (§4.5): p_s, the plastic shell alone when eps_l >= x_b, else with the
    // locked-elastic zone (4G/3) [Li2(x_b) - Li2(eps_l)].
    if eps >= x_b {
        return plastic_shell(eps, y, et);
    }
    return mad(mul(g, PEN_FOUR_THIRDS), li2(x_b) - li2(eps), plastic_shell(x_b, y, et));
}

fn cavity(eps: f32, y: f32, g: f32, et: f32) -> Cavity {
    var o: Cavity;
    // §0 step 3: lam = eps_l^(1/3), B1 = 1/(1 + lam + lam^2), B2 = 1.5 B1 + lam/2.
    let lam = cbrt_e(eps);
    o.lam = lam;
    o.b1 = div(1.0, mad(lam, lam, 1.0 + lam));
    o.b2 = mad(1.5, o.b1, 0.5 * lam);
    // §0 step 4: x_b = 1 - e^(-Y/(2G)) (§4.4), then p_s.
    o.x_b = -expm1_e(-div(y, 2.0 * g));
    o.p_s = static_pressure(eps, o.x_b, y, g, et);
    return o;
}

fn j_term(zeta: f32, mu: f32, x: f32, w: f32, acc: f32) -> f32 {
    let z = mul(zeta, x);
    let s = mul(z, 2.0 - z);
    return mad(w, div(s, mad(mu, s, 1.0)), acc);
}

fn j_integral(zeta: f32, mu: f32) -> f32 {
    // §0 step 5 (§5.1): j(zeta; mu) = int_0^zeta s/(1 + mu s) dz, s = z(2 - z).
    var acc = 0.0;
    acc = j_term(zeta, mu, PEN_GL_X1, PEN_GL_W1, acc);
    acc = j_term(zeta, mu, PEN_GL_X2, PEN_GL_W2, acc);
    acc = j_term(zeta, mu, PEN_GL_X3, PEN_GL_W3, acc);
    acc = j_term(zeta, mu, PEN_GL_X4, PEN_GL_W4, acc);
    acc = j_term(zeta, mu, PEN_GL_X5, PEN_GL_W5, acc);
    acc = j_term(zeta, mu, PEN_GL_X6, PEN_GL_W6, acc);
    acc = j_term(zeta, mu, PEN_GL_X7, PEN_GL_W7, acc);
    acc = j_term(zeta, mu, PEN_GL_X8, PEN_GL_W8, acc);
    acc = j_term(zeta, mu, PEN_GL_X9, PEN_GL_W8, acc);
    acc = j_term(zeta, mu, PEN_GL_X10, PEN_GL_W7, acc);
    acc = j_term(zeta, mu, PEN_GL_X11, PEN_GL_W6, acc);
    acc = j_term(zeta, mu, PEN_GL_X12, PEN_GL_W5, acc);
    acc = j_term(zeta, mu, PEN_GL_X13, PEN_GL_W4, acc);
    acc = j_term(zeta, mu, PEN_GL_X14, PEN_GL_W3, acc);
    acc = j_term(zeta, mu, PEN_GL_X15, PEN_GL_W2, acc);
    acc = j_term(zeta, mu, PEN_GL_X16, PEN_GL_W1, acc);
    return mul(zeta, acc);
}

fn j_one_series(x: f32) -> f32 {
    var acc = PEN_J1_C20;
    acc = mad(acc, x, PEN_J1_C19);
    acc = mad(acc, x, PEN_J1_C18);
    acc = mad(acc, x, PEN_J1_C17);
    acc = mad(acc, x, PEN_J1_C16);
    acc = mad(acc, x, PEN_J1_C15);
    acc = mad(acc, x, PEN_J1_C14);
    acc = mad(acc, x, PEN_J1_C13);
    acc = mad(acc, x, PEN_J1_C12);
    acc = mad(acc, x, PEN_J1_C11);
    acc = mad(acc, x, PEN_J1_C10);
    acc = mad(acc, x, PEN_J1_C9);
    acc = mad(acc, x, PEN_J1_C8);
    acc = mad(acc, x, PEN_J1_C7);
    acc = mad(acc, x, PEN_J1_C6);
    acc = mad(acc, x, PEN_J1_C5);
    acc = mad(acc, x, PEN_J1_C4);
    acc = mad(acc, x, PEN_J1_C3);
    acc = mad(acc, x, PEN_J1_C2);
    acc = mad(acc, x, PEN_J1_C1);
    return acc;
}

fn j_one(mu: f32) -> f32 {
    // §5.1: j(1; mu), the energy integral of the whole shallow phase.
    let y = div(1.0, 1.0 + mu);
    let x = mul(mu, y);
    if x <= 0.5 {
        return mul(y, j_one_series(x));
    }
    let b = sqrt_e(x);
    let artanh_b = 0.5 * log1p_e(div(mul(2.0 * b, 1.0 + b), y));
    let bracket = 1.0 - mul(y, div(artanh_b, b));
    return mul(div(y, x), bracket);
}

fn bisect_j(goal: f32, mu: f32) -> f32 {
    var lo = 0.0;
    var hi = 1.0;
    for (var i = 0u; i < 64u; i++) {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if j_integral(mid, mu) - goal < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return 0.5 * (lo + hi);
}

struct Penetration {
    v0: f32,
    q_over_d: f32,
    shallow: bool,
}

fn projected(p_s: f32, k: f32, rho_p: f32, mu: f32, v: f32) -> Penetration {
    var o: Penetration;
    // §0 step 5 (§5.1): L = ln(1 + K V^2/p_s), E_R = (3K/(2 rho_p)) j(1; mu).
    let rate = mul(1.5, div(k, rho_p));
    let l = log1p_e(div(mul(k, mul(v, v)), p_s));
    let e_r = mul(rate, j_one(mu));
    if l > e_r {
        // Deep (L > E_R): v0^2 = (p_s/K) (e^(L - E_R) - 1),
        // q_t/D = 1/2 + (rho_p (1 + mu)/(3K)) (L - E_R).
        let deep = l - e_r;
        o.v0 = sqrt_e(mul(div(p_s, k), expm1_e(deep)));
        o.q_over_d = mad(div(mul(rho_p, 1.0 + mu), 3.0 * k), deep, 0.5);
        o.shallow = false;
    } else {
        // Shallow (L <= E_R): q_t/D = zeta*/2, where (3K/(2 rho_p)) j(zeta*; mu) = L.
        let zeta = bisect_j(div(l, rate), mu);
        o.v0 = 0.0;
        o.q_over_d = 0.5 * zeta;
        o.shallow = true;
    }
    return o;
}

fn cosine_slope(z: f32, w: f32, sr: f32, dr: f32, mu: f32) -> f32 {
    // §5.3: du/dzeta = -(3/(2 rho_p)) [p_s (1-c^2) + (rho B2/2)(1-c^4) u]/(1 + mu_c (1-c^3)),
    // here in w = u/V^2.
    let c = 1.0 - z;
    let cap2 = mul(z, 2.0 - z);
    let cap3 = mul(z, mad(z, z - 3.0, 3.0));
    let cap4 = mul(cap2, mad(c, c, 1.0));
    return -div(mad(sr, cap2, mul(mul(dr, cap4), w)), mad(mu, cap3, 1.0));
}

fn cosine_rk4(z: f32, w: f32, h: f32, sr: f32, dr: f32, mu: f32) -> f32 {
    let hh = 0.5 * h;
    let k1 = cosine_slope(z, w, sr, dr, mu);
    let k2 = cosine_slope(z + hh, mad(hh, k1, w), sr, dr, mu);
    let k3 = cosine_slope(z + hh, mad(hh, k2, w), sr, dr, mu);
    let k4 = cosine_slope(z + h, mad(h, k3, w), sr, dr, mu);
    return mad(mul(h, PEN_SIXTH), k1 + 2.0 * k2 + 2.0 * k3 + k4, w);
}

fn bisect_step(z: f32, w: f32, h: f32, sr: f32, dr: f32, mu: f32) -> f32 {
    var lo = 0.0;
    var hi = 1.0;
    for (var i = 0u; i < 64u; i++) {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if -cosine_rk4(z, w, mul(h, mid), sr, dr, mu) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return 0.5 * (lo + hi);
}

fn cosine(p_s: f32, k: f32, rho_p: f32, mu: f32, v: f32) -> Penetration {
    var o: Penetration;
    let v2 = mul(v, v);
    let sr = div(mul(1.5, p_s), mul(rho_p, v2));
    let dr = mul(0.75, div(k, rho_p));
    // §5.3 shallow phase: from w(0) = 1 (u(0) = V^2) to zeta = 1, or to the stop,
    // q_t/D = zeta/2.
    let h = PEN_COSINE_H;
    var w = 1.0;
    for (var step = 0u; step < 256u; step++) {
        let z = mul(h, f32(step));
        let next = cosine_rk4(z, w, h, sr, dr, mu);
        if next <= 0.0 {
            let zeta = mad(h, bisect_step(z, w, h, sr, dr, mu), z);
            o.v0 = 0.0;
            o.q_over_d = 0.5 * zeta;
            o.shallow = true;
            return o;
        }
        w = next;
    }
    // §5.3 deep phase: q_t/D = 1/2 + (2 rho_p (1 + mu_c)/(3K)) ln(1 + K v0^2/(2 p_s)).
    let v0_sq = mul(w, v2);
    let coef = div(mul(2.0 * rho_p, 1.0 + mu), 3.0 * k);
    let deep = mul(coef, log1p_e(div(mul(k, v0_sq), 2.0 * p_s)));
    o.v0 = sqrt_e(v0_sq);
    o.q_over_d = 0.5 + deep;
    o.shallow = false;
    return o;
}

// ---- One sample ----

fn inputs(x: array<f32, 12>, n_inputs: u32, bad: ptr<function, u32>) -> Inputs {
    let has_g = n_inputs > 11u;
    var o: Inputs;
    o.d = x[0];
    o.rho_p = x[1];
    o.rho = x[2];
    o.y = x[3];
    o.e = x[4];
    o.et = x[5];
    o.c0 = x[6];
    o.s = x[7];
    o.c0p = x[8];
    o.sp = x[9];
    o.v = x[10];
    o.g = select(div(x[4], 3.0), x[11], has_g);
    let sh = 8u;
    var xv = x;
    var b = 0u;
    for (var i = 0u; i < 11u; i++) {
        let xi = xv[i];
        let ok = select(positive(xi), non_negative(xi), i == 5u);
        b = b | bit(!ok, sh + i);
    }
    b = b | bit(has_g && !positive(x[11]), sh + 11u);
    *bad = b;
    return o;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let local = gid.x + gid.y * nwg.x * 64u;
    if local >= P.count {
        return;
    }
    let lo = P.base_lo + local;
    let hi = P.base_hi + select(0u, 1u, lo < local);
    var x: array<f32, 12>;
    var z: array<f32, 16>;
    var block = 0xFFFFFFFFu;
    var words = vec4<u32>(0u);
    let n = min(P.n_inputs, 12u);
    for (var i = 0u; i < n; i++) {
        let d = dists[i];
        if d.kind == 6u {
            // Batch runs have fewer than 2^32 rows: the low index word is the row.
            x[i] = given[lo * P.n_inputs + d.slot];
            continue;
        }
        let b = d.slot >> 2u;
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
    for (var i = 0u; i < n; i++) {
        let d = dists[i];
        if d.row != 0u {
            let r = P.n_inputs + 2u * (d.row - 1u);
            x[i] = correlated_input(d, z, dists[r], dists[r + 1u]);
        }
    }

    var bad = 0u;
    let inp = inputs(x, n, &bad);
    let sh = 8u;
    // §3: locking state (steps 1-2).
    let lock = locking_state(inp);
    let u_p_raw = lock.x;
    let eps = lock.y;
    bad = bad | bit(bad == 0u && !(eps >= 0.0 && eps < 1.0), sh + 12u);
    // §3: rho_l = rho/(1 - eps_l).
    let rho_l = div(inp.rho, 1.0 - eps);
    // §4.5: cavity-pressure coefficients (steps 3-4).
    let cav = cavity(eps, inp.y, inp.g, inp.et);
    // §5: added mass, shallow and deep phases (step 5). mu = (3/4) B1 rho/rho_p (projected,
    // §5.1) or B1 rho/(2 rho_p) (cosine, §5.3), 0 without the B1 term; K = rho B2.
    let ratio = div(inp.rho, inp.rho_p);
    let am = P.added_mass != 0u;
    let coef = select(0.75, 0.5, P.force == 1u);
    let mu = select(0.0, mul(mul(coef, cav.b1), ratio), am);
    let k = mul(inp.rho, cav.b2);
    var pen: Penetration;
    if P.force == 1u {
        pen = cosine(cav.p_s, k, inp.rho_p, mu, inp.v);
    } else {
        pen = projected(cav.p_s, k, inp.rho_p, mu, inp.v);
    }
    let q_t_raw = mul(pen.q_over_d, inp.d);
    let hugoniot = P.locking <= 2u;
    let all_finite = (!hugoniot || finite(u_p_raw))
        && finite(eps)
        && finite(rho_l)
        && finite(cav.b1)
        && finite(cav.b2)
        && finite(cav.p_s)
        && finite(mu)
        && finite(pen.v0)
        && finite(q_t_raw)
        && finite(pen.q_over_d);
    bad = bad | bit(bad == 0u && !all_finite, sh + 13u);
    let ok = bad == 0u;
    let nan = f32_nan();
    let q_t = select(nan, q_t_raw, ok);

    // §10: the limit states q_t > h and the perforation and spall proxies q_t > h/k.
    let fl = bad
        | bit(ok && P.h > 0.0 && q_t > P.h, 0u)
        | bit(ok && P.h_perforation > 0.0 && q_t > P.h_perforation, 1u)
        | bit(ok && P.h_spall > 0.0 && q_t > P.h_spall, 2u)
        | bit(ok && pen.shallow, 3u);

    let base = local * P.record_words;
    for (var i = 0u; i < n; i++) {
        records[base + i] = bitcast<u32>(x[i]);
    }
    records[base + n] = bitcast<u32>(select(nan, u_p_raw, ok && hugoniot));
    records[base + n + 1u] = bitcast<u32>(select(nan, eps, ok));
    records[base + n + 2u] = bitcast<u32>(select(nan, rho_l, ok));
    records[base + n + 3u] = bitcast<u32>(select(nan, cav.b1, ok));
    records[base + n + 4u] = bitcast<u32>(select(nan, cav.b2, ok));
    records[base + n + 5u] = bitcast<u32>(select(nan, cav.p_s, ok));
    records[base + n + 6u] = bitcast<u32>(select(nan, mu, ok));
    records[base + n + 7u] = bitcast<u32>(select(nan, pen.v0, ok));
    records[base + n + 8u] = bitcast<u32>(q_t);
    records[base + n + 9u] = bitcast<u32>(select(nan, pen.q_over_d, ok));
    records[base + n + 10u] = bitcast<u32>(select(nan, select(0.0, 1.0, pen.shallow), ok));
    records[base + n + 11u] = fl;
}
