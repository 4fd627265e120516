// cubic.wgsl: one invocation per sample: sampling, the groups and the energy-sink words exactly
// as energy_sink.wgsl records them, then the linearized-stability cubic of design/dualspin.md 3b
// about the rigid nutation root (w = s - i lambda), its three roots by Aberth sweeps, the
// dominant root, T_lin, P_lin and the flag word. Twin of src/kernels/cubic.rs (same functions,
// same order of operations). Complex numbers are vec2<f32> (x = re, y = im).

// The groups and energy-sink functions come from energy_sink.wgsl (src/kernels/cubic.rs).

// ---- Complex arithmetic in the exact op set.

fn cmul(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(mad(a.x, b.x, -mul(a.y, b.y)), mad(a.x, b.y, mul(a.y, b.x)));
}

fn cdiv(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    let s = rcp(abs(b.x) + abs(b.y));
    let br = mul(b.x, s);
    let bi = mul(b.y, s);
    let k = mul(s, rcp(mad(br, br, mul(bi, bi))));
    return vec2<f32>(mul(mad(a.x, br, mul(a.y, bi)), k), mul(mad(a.y, br, -mul(a.x, bi)), k));
}

fn crcp(b: vec2<f32>) -> vec2<f32> {
    let s = rcp(abs(b.x) + abs(b.y));
    let br = mul(b.x, s);
    let bi = mul(b.y, s);
    let k = mul(s, rcp(mad(br, br, mul(bi, bi))));
    return vec2<f32>(mul(br, k), -mul(bi, k));
}

// ---- The cubic: ib w^3 + (eta + i b) w^2 + (c + i le) w + i c0.

struct Cubic {
    ib: f32,
    ib2: f32,
    eta: f32,
    b: f32,
    c: f32,
    le: f32,
    c0: f32,
}

fn cubic_coefficients(g: Groups, lambda: f32, cap_lambda: f32) -> Cubic {
    // §3b about the rigid nutation root, w = s - i lambda (docs/dualspin.md §9):
    // I_b w^3 + (eta + i B) w^2 + (C + i lambda eta) w + i h1 Lambda^2 = 0.
    // h1 = alpha rho + beta1 = lambda + q, the factor of Eq. 6.
    let h1 = mad(g.alpha, g.rho, g.beta1);
    // §2: I_b = beta2 (1 - beta2) - gamma, the free-free bending inertia.
    let ib = mad(g.beta2, 1.0 - g.beta2, -g.gamma);
    // B = (I_b - gamma) h1 + Lambda (1 - 2 beta2),
    // C = sigma + h1 (gamma h1 - Lambda (1 - 2 beta2)) + Lambda^2.
    let u = mad(-2.0, g.beta2, 1.0);
    let lu = mul(cap_lambda, u);
    let b = mad(ib - g.gamma, h1, lu);
    let c = mad(h1, mad(g.gamma, h1, -lu), mad(cap_lambda, cap_lambda, g.sigma));
    let c0 = mul(mul(h1, cap_lambda), cap_lambda);
    var k: Cubic;
    k.ib = ib;
    k.ib2 = 2.0 * ib;
    k.eta = g.eta;
    k.b = b;
    k.c = c;
    k.le = mul(lambda, g.eta);
    k.c0 = c0;
    return k;
}

// F(z) in .xy, F'(z) in .zw.
fn horner(k: Cubic, z: vec2<f32>) -> vec4<f32> {
    let v1 = vec2<f32>(mad(k.ib, z.x, k.eta), mad(k.ib, z.y, k.b));
    let d2 = vec2<f32>(mad(k.ib2, z.x, k.eta), mad(k.ib2, z.y, k.b));
    let v2 = cmul(v1, z) + vec2<f32>(k.c, k.le);
    let d3 = cmul(d2, z) + v2;
    let t = cmul(v2, z);
    return vec4<f32>(t.x, t.y + k.c0, d3.x, d3.y);
}

fn cubic_coefficients_s(g: Groups, lambda: f32, ib: f32) -> Cubic {
    // §3b in s, with q = r + rho, p = 1 + rho, E = beta2 q - beta1 p, G = E + beta2 q:
    // I_b s^3 + (eta + i B0) s^2 + (C0 - i lambda eta) s + i D0 = 0.
    let q = g.r + g.rho;
    let p = 1.0 + g.rho;
    let e = mad(g.beta2, q, -mul(g.beta1, p));
    let gy = mad(g.beta2, q, e);
    let el = e + lambda;
    let ob = 1.0 - g.beta2;
    let b = mad(ob, gy, -mad(g.beta2, el, mul(g.gamma, mad(2.0, q, -lambda))));
    let gq = mul(g.gamma, q);
    let c = mad(gq, mad(-2.0, lambda, q), mad(gy, el, g.sigma)) - mul(mul(ob, q), e);
    let c0 = mad(mul(q, e), el, -mul(lambda, mad(gq, q, g.sigma)));
    var k: Cubic;
    k.ib = ib;
    k.ib2 = 2.0 * ib;
    k.eta = g.eta;
    k.b = b;
    k.c = c;
    k.le = -mul(lambda, g.eta);
    k.c0 = c0;
    return k;
}

fn polish_s(k: Cubic, s0: vec2<f32>) -> vec2<f32> {
    var s = s0;
    for (var it = 0u; it < POLISH_STEPS; it++) {
        let h = horner(k, s);
        let corr = cdiv(h.xy, h.zw);
        let ok = finite(corr.x) && finite(corr.y);
        s = vec2<f32>(select(s.x, s.x - corr.x, ok), select(s.y, s.y - corr.y, ok));
    }
    return s;
}

struct Starts {
    z0: vec2<f32>,
    z1: vec2<f32>,
    z2: vec2<f32>,
}

fn start_values(k: Cubic) -> Starts {
    let a0 = abs(k.c0);
    let a1 = abs(k.c) + abs(k.le);
    let a2 = abs(k.eta) + abs(k.b);
    let a3 = abs(k.ib);
    let fl = mul(((a0 + a1) + a2) + a3, CUBIC_FLOOR);
    let l0 = ln_e(select(a0, fl, a0 < fl));
    let l1 = ln_e(select(a1, fl, a1 < fl));
    let l2 = ln_e(select(a2, fl, a2 < fl));
    let l3 = ln_e(select(a3, fl, a3 < fl));
    let on1 = mul(2.0, l1) >= l0 + l2 && mul(3.0, l1) >= mad(2.0, l0, l3);
    let on2 = mul(2.0, l2) >= l1 + l3 && mul(3.0, l2) >= mad(2.0, l3, l0);
    let e01 = l0 - l1;
    let e12 = l1 - l2;
    let e23 = l2 - l3;
    let e02 = mul(0.5, l0 - l2);
    let e13 = mul(0.5, l1 - l3);
    let e03 = mul(l0 - l3, CUBIC_THIRD);
    let ea = select(select(e03, e02, on2), e01, on1);
    let eb = select(select(e03, e02, on2), select(e13, e12, on2), on1);
    let ec = select(select(e03, e13, on1), e23, on2);
    let ra = exp_e(ea);
    let rb = exp_e(eb);
    let rc = exp_e(ec);
    var st: Starts;
    st.z0 = vec2<f32>(mul(ra, 0.75), mul(ra, 0.5));
    st.z1 = vec2<f32>(mul(rb, -0.5), mul(rb, 0.75));
    st.z2 = vec2<f32>(mul(rc, -0.25), -rc);
    return st;
}

fn aberth_step(k: Cubic, z: vec2<f32>, a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    let h = horner(k, z);
    let n = cdiv(h.xy, h.zw);
    let s = crcp(z - a) + crcp(z - b);
    let ns = cmul(n, s);
    let corr = cdiv(n, vec2<f32>(1.0 - ns.x, -ns.y));
    let ok = finite(corr.x) && finite(corr.y);
    return vec2<f32>(select(z.x, z.x - corr.x, ok), select(z.y, z.y - corr.y, ok));
}

struct LinearMode {
    re_s: f32,
    im_s: f32,
    t_lin_tau: f32,
    p_lin_tau: f32,
    degenerate: bool,
}

fn dominant(
    k: Cubic, ks: Cubic, z0: vec2<f32>, z1: vec2<f32>, z2: vec2<f32>, lambda: f32
) -> LinearMode {
    let coef_ok = k.ib != 0.0
        && finite(k.ib)
        && finite(k.eta)
        && finite(k.b)
        && finite(k.c)
        && finite(k.le)
        && finite(k.c0);
    let roots_ok = finite(z0.x)
        && finite(z0.y)
        && finite(z1.x)
        && finite(z1.y)
        && finite(z2.x)
        && finite(z2.y);
    // §3b: the dominant mode is the root with the largest real part; s = i lambda + w.
    let up1 = z1.x > z0.x;
    let wr1 = select(z0.x, z1.x, up1);
    let wi1 = select(z0.y, z1.y, up1);
    let up2 = z2.x > wr1;
    let wr = select(wr1, z2.x, up2);
    let wi = select(wi1, z2.y, up2);
    let s0 = vec2<f32>(wr, lambda + wi);
    let near0 = abs(s0.x) + abs(s0.y) < abs(wr) + abs(wi);
    let sp = polish_s(ks, s0);
    var m: LinearMode;
    m.re_s = select(s0.x, sp.x, near0);
    m.im_s = select(s0.y, sp.y, near0);
    // §3b: T_lin = -1/Re s, P_lin = 2 pi/|Im s|.
    m.t_lin_tau = select(div(-1.0, m.re_s), f32_inf(), m.re_s == 0.0);
    m.p_lin_tau = select(div(TAU, abs(m.im_s)), f32_inf(), m.im_s == 0.0);
    m.degenerate = !(coef_ok && roots_ok);
    return m;
}

fn linear_mode(g: Groups, sr: SinkResult) -> LinearMode {
    let k = cubic_coefficients(g, sr.lambda, sr.cap_lambda);
    let ks = cubic_coefficients_s(g, sr.lambda, k.ib);
    let st = start_values(k);
    var z0 = st.z0;
    var z1 = st.z1;
    var z2 = st.z2;
    for (var it = 0u; it < ABERTH_STEPS; it++) {
        z0 = aberth_step(k, z0, z1, z2);
        z1 = aberth_step(k, z1, z0, z2);
        z2 = aberth_step(k, z2, z0, z1);
    }
    return dominant(k, ks, z0, z1, z2, sr.lambda);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let local = gid.x + gid.y * nwg.x * 64u;
    if local >= P.count {
        return;
    }
    let s = sink_record(local);
    let g = s.g;
    let sr = s.sr;
    let rw = s.rw;
    let fl = s.fl;

    let m = linear_mode(g, sr);
    let dg = m.degenerate;
    // The cubic's stability (Re s < 0) against Eq. 6's (the energy-sink STABLE bit).
    let c_stable = m.re_s < 0.0;
    let sink_stable = (fl & 1u) != 0u;
    let cfl = (fl & CUBIC_COPIED_MASK)
        | bit(c_stable && !dg, 0u)
        | bit(c_stable != sink_stable && !dg, 1u)
        | bit(dg, 2u);

    let base = s.next;
    records[base + 0u] = bitcast<u32>(canonical(select(m.re_s, f32_nan(), dg)));
    records[base + 1u] = bitcast<u32>(canonical(select(m.im_s, f32_nan(), dg)));
    records[base + 2u] = bitcast<u32>(canonical(select(m.t_lin_tau, f32_nan(), dg)));
    records[base + 3u] = bitcast<u32>(canonical(select(m.p_lin_tau, f32_nan(), dg)));
    records[base + 4u] = bitcast<u32>(canonical(select(mul(m.t_lin_tau, rw), f32_nan(), dg)));
    records[base + 5u] = bitcast<u32>(canonical(select(mul(m.p_lin_tau, rw), f32_nan(), dg)));
    records[base + 6u] = cfl;
}
