// dualspin_groups.wgsl: the groups of the dual-spin model from sampled inputs (Eqs. 1-4, 22),
// the validity and realizability bits, and the energy-sink quantities (Eqs. 5-8, 27, 29).
// Shared by the energy_sink and cubic kernels (assembled into both modules by
// src/shaders.rs); twin of the same functions in src/kernels/energy_sink.rs.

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
}

fn energy_sink(g: Groups, t0_tau: f32) -> SinkResult {
    var o: SinkResult;
    let lambda = mad(g.rho, g.alpha - 1.0, g.beta1) - g.r;
    let cap_lambda = mad(g.rho, mad(g.alpha, g.beta2, -g.beta1), mul(g.beta1, g.beta2 - 1.0));
    let h1 = mad(g.alpha, g.rho, g.beta1);
    let eq6 = mul(h1, lambda);
    let lam2 = mul(cap_lambda, cap_lambda);
    let le = mul(lambda, g.eta);
    let num = mad(g.sigma, g.sigma, mul(le, le));
    let den = mul(mul(lam2, g.eta), eq6);
    let inf_signed = select(f32_inf(), -f32_inf(), eq6 < 0.0);
    o.t_tau = select(div(num, den), inf_signed, den == 0.0);
    let tmin_den = mul(lam2, abs(h1));
    o.t_abs_min = select(div(2.0 * g.sigma, tmin_den), f32_inf(), tmin_den == 0.0);
    o.p = select(div(TAU, abs(lambda)), f32_inf(), lambda == 0.0);
    let diss_num = mul(mul(g.eta, mul(lambda, lambda)), lam2);
    o.dissipation = select(div(diss_num, num), 0.0, diss_num == 0.0);
    o.sigma_min = mul(0.5 * lam2, abs(mul(t0_tau, h1)));
    o.lambda = lambda;
    o.cap_lambda = cap_lambda;
    o.eq6 = eq6;
    return o;
}
