// dist.wgsl: the input distributions, twin of src/sampling/dist/mod.rs.

struct Dist {
    kind: u32,
    slot: u32,
    row: u32,
    pad: u32,
    p: array<vec4<f32>, 2>,
}

fn inv_norm_cdf(p: f32) -> f32 {
    let neg = p < 0.5;
    let pl = select(1.0 - p, p, neg);
    let w = -ln_e(mul(4.0 * pl, 1.0 - pl));
    let x = 1.0 - mul(2.0, pl);
    var g: f32;
    if w < NORM_W_SPLIT {
        let u = w - NORM_W_MID;
        var h = NORM_CENTRAL10;
        h = mad(h, u, NORM_CENTRAL9);
        h = mad(h, u, NORM_CENTRAL8);
        h = mad(h, u, NORM_CENTRAL7);
        h = mad(h, u, NORM_CENTRAL6);
        h = mad(h, u, NORM_CENTRAL5);
        h = mad(h, u, NORM_CENTRAL4);
        h = mad(h, u, NORM_CENTRAL3);
        h = mad(h, u, NORM_CENTRAL2);
        h = mad(h, u, NORM_CENTRAL1);
        h = mad(h, u, NORM_CENTRAL0);
        g = h;
    } else {
        let s = sqrt_e(w);
        if s < NORM_S_SPLIT {
            let u = s - NORM_S_TAIL_MID;
            var h = NORM_TAIL9;
            h = mad(h, u, NORM_TAIL8);
            h = mad(h, u, NORM_TAIL7);
            h = mad(h, u, NORM_TAIL6);
            h = mad(h, u, NORM_TAIL5);
            h = mad(h, u, NORM_TAIL4);
            h = mad(h, u, NORM_TAIL3);
            h = mad(h, u, NORM_TAIL2);
            h = mad(h, u, NORM_TAIL1);
            h = mad(h, u, NORM_TAIL0);
            g = h;
        } else {
            let u = s - NORM_S_FAR_MID;
            var h = NORM_FAR_TAIL8;
            h = mad(h, u, NORM_FAR_TAIL7);
            h = mad(h, u, NORM_FAR_TAIL6);
            h = mad(h, u, NORM_FAR_TAIL5);
            h = mad(h, u, NORM_FAR_TAIL4);
            h = mad(h, u, NORM_FAR_TAIL3);
            h = mad(h, u, NORM_FAR_TAIL2);
            h = mad(h, u, NORM_FAR_TAIL1);
            h = mad(h, u, NORM_FAR_TAIL0);
            g = h;
        }
    }
    let z = mul(x, g);
    return select(z, -z, neg);
}

fn normal_quantile(t: f32, upper: bool) -> f32 {
    let z = inv_norm_cdf(t);
    return select(z, -z, upper);
}

fn normal_tail(x0: f32) -> f32 {
    let x = clamp(x0, 0.0, NORM_Q_X_MAX);
    let xh = bitcast<f32>(bitcast<u32>(x) & 0xFFFFF000u);
    let xl = x - xh;
    let r = rcp(4.0 + x);
    let u = mul(x, r) - NORM_Q_MID;
    var h = NORM_Q10;
    h = mad(h, u, NORM_Q9);
    h = mad(h, u, NORM_Q8);
    h = mad(h, u, NORM_Q7);
    h = mad(h, u, NORM_Q6);
    h = mad(h, u, NORM_Q5);
    h = mad(h, u, NORM_Q4);
    h = mad(h, u, NORM_Q3);
    h = mad(h, u, NORM_Q2);
    h = mad(h, u, NORM_Q1);
    h = mad(h, u, NORM_Q0);
    let e = mul(exp_e(-0.5 * mul(xh, xh)), exp_e(-mul(0.5 * xl, x + xh)));
    return clamp(mul(e, mul(4.0 * r, h)), TWO_M65, 0.5);
}

fn dist_sample(d: Dist, t: f32, upper: bool) -> f32 {
    let p0 = d.p[0];
    let p1 = d.p[1];
    switch d.kind {
        case 0u: { return p0.x; }
        case 1u: { return select(mad(t, p0.y, p0.x), p0.z - mul(t, p0.y), upper); }
        case 2u: { return mad(p0.y, normal_quantile(t, upper), p0.x); }
        case 3u: { return exp_e(mad(p0.y, normal_quantile(t, upper), p0.x)); }
        case 4u: {
            var z: f32;
            if p1.w >= 0.0 {
                let q = select(mad(t, p0.w, p0.z), mad(t, p0.w, p1.w), upper);
                z = normal_quantile(clamp(q, P_MIN, P_MAX), upper);
            } else {
                let u = select(t, 1.0 - t, upper);
                z = inv_norm_cdf(clamp(mad(u, p0.w, p0.z), P_MIN, P_MAX));
            }
            z = select(z, -z, p1.x != 0.0);
            return clamp(mad(p0.y, z, p0.x), p1.y, p1.z);
        }
        case 5u: {
            let u = select(t, 1.0 - t, upper);
            let v = select(1.0 - t, t, upper);
            let left = u < p1.x;
            let s = sqrt_e(mul(select(v, u, left), select(p0.w, p0.z, left)));
            return select(p0.y - s, p0.x + s, left);
        }
        default: { return f32_nan(); }
    }
}

fn dist_score(d: Dist, z: f32) -> f32 {
    let p0 = d.p[0];
    switch d.kind {
        case 2u: { return mad(p0.y, z, p0.x); }
        case 3u: { return exp_e(mad(p0.y, z, p0.x)); }
        default: { return dist_sample(d, normal_tail(abs(z)), z > 0.0); }
    }
}
