//! The linear part of a coning trajectory, for the integrating-factor integrator (Lawson's
//! RK4, `docs/dualspin.md` §7b): the Jacobian `L` of §3's right-hand side at the steady spin
//! (the state `y = 0` of `(th2, th3, du1, u2, u3, u4, u5)`), and the matrices that advance
//! `y' = L y` over a step exactly. The stiff overdamped bending root lies in `L`, so a step
//! advanced through `e^{hL}` is stable at any `h`, and only the small nonlinear rest
//! `f(y) - L y` is left to the Runge-Kutta stages.

use super::eom::{Dynamics, ExactModel, Groups};

/// A 7x7 matrix, row-major.
pub type Mat7 = [[f64; 7]; 7];

/// The Jacobian of the exact model at the steady spin, by central differences of step `1e-7`
/// (truncation ~1e-14, rounding ~1e-9 relative: far below the f32 the kernel rounds it to; the
/// integrator is exact for any `L`, whose error only moves work between the two parts).
pub fn steady_jacobian(g: &Groups) -> Mat7 {
    const D: f64 = 1e-7;
    let m = ExactModel::new(g);
    let f = |y: &[f64; 7]| {
        let mut x = *y;
        x[2] += g.rho;
        m.rhs(&x)
    };
    let mut jac = [[0.0; 7]; 7];
    for j in 0..7 {
        let (mut up, mut down) = ([0.0; 7], [0.0; 7]);
        up[j] = D;
        down[j] = -D;
        let (a, b) = (f(&up), f(&down));
        for i in 0..7 {
            jac[i][j] = (a[i] - b[i]) / (2.0 * D);
        }
    }
    jac
}

/// `phi1(h L) L = (e^{hL} - I)/h`, so that `e^{hL} = I + h phi1(hL) L`: the increment form the
/// kernel adds to `y` with compensation. `phi1(X)` is the upper-right block of the exponential of
/// `[[X, I], [0, 0]]`, which needs no subtraction of nearly equal matrices.
pub fn increment_matrix(l: &Mat7, h: f64) -> Mat7 {
    let mut aug = [[0.0; 14]; 14];
    for i in 0..7 {
        for j in 0..7 {
            aug[i][j] = h * l[i][j];
        }
        aug[i][7 + i] = 1.0;
    }
    let e = expm(&aug);
    let mut out = [[0.0; 7]; 7];
    for i in 0..7 {
        for j in 0..7 {
            out[i][j] = (0..7).map(|k| e[i][7 + k] * l[k][j]).sum();
        }
    }
    out
}

type Mat14 = [[f64; 14]; 14];

fn matmul(a: &Mat14, b: &Mat14) -> Mat14 {
    let mut c = [[0.0; 14]; 14];
    for i in 0..14 {
        for k in 0..14 {
            let aik = a[i][k];
            for j in 0..14 {
                c[i][j] += aik * b[k][j];
            }
        }
    }
    c
}

/// `e^M` by scaling and squaring: `M / 2^s` of norm at most 1/2, its Taylor series to degree 20
/// (remainder below 1e-25), squared `s` times.
fn expm(m: &Mat14) -> Mat14 {
    let norm = m
        .iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if !norm.is_finite() {
        return [[f64::NAN; 14]; 14];
    }
    let s = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(s);
    let a: Mat14 = std::array::from_fn(|i| std::array::from_fn(|j| m[i][j] * scale));
    let mut term: Mat14 = std::array::from_fn(|i| std::array::from_fn(|j| f64::from(i == j)));
    let mut sum = term;
    for k in 1..=20 {
        term = matmul(&term, &a);
        for (row, t) in sum.iter_mut().zip(term.iter_mut()) {
            for (x, v) in row.iter_mut().zip(t.iter_mut()) {
                *v /= f64::from(k);
                *x += *v;
            }
        }
    }
    for _ in 0..s {
        sum = matmul(&sum, &sum);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dualspin::linear::C64;

    #[test]
    fn increment_matrix_of_a_damped_oscillator_is_its_exact_flow() {
        // x'' + 2 z w x' + w^2 x = 0 as y = (x, v): e^{hL} in closed form (underdamped).
        let (w, z, h) = (1.3f64, 0.2f64, 0.7f64);
        let mut l = [[0.0; 7]; 7];
        l[0][1] = 1.0;
        l[1][0] = -w * w;
        l[1][1] = -2.0 * z * w;
        // A stiff decoupled root: e^{-500 h} is 0 to f64, (e^{hL} - I)/h = -1/h.
        l[2][2] = -500.0;
        let a = increment_matrix(&l, h);
        let wd = w * (1.0 - z * z).sqrt();
        let (s, c, ex) = ((wd * h).sin(), (wd * h).cos(), (-z * w * h).exp());
        let e00 = ex * (c + z * w / wd * s);
        let e01 = ex * s / wd;
        let e10 = -ex * w * w / wd * s;
        let e11 = ex * (c - z * w / wd * s);
        let want = [[e00 - 1.0, e01], [e10, e11 - 1.0]];
        for i in 0..2 {
            for j in 0..2 {
                let got = a[i][j] * h;
                assert!(
                    (got - want[i][j]).abs() < 1e-12,
                    "({i},{j}): {got} vs {}",
                    want[i][j]
                );
            }
        }
        assert!((a[2][2] * h + 1.0).abs() < 1e-12, "stiff root: {}", a[2][2]);
    }

    #[test]
    fn the_steady_spin_is_an_equilibrium_and_its_jacobian_has_the_cubic_roots() {
        let g = crate::model::dualspin::eom::tests::G;
        let m = ExactModel::new(&g);
        let f0 = m.rhs(&[0.0, 0.0, g.rho, 0.0, 0.0, 0.0, 0.0]);
        assert!(f0.iter().all(|v| v.abs() < 1e-15), "{f0:?}");
        // Each root s of the linearized cubic (§3b) is an eigenvalue of L: det(s I - L) = 0,
        // relative to the determinant's size (the product of the rows' norms).
        let l = steady_jacobian(&g);
        for s in super::super::linear::cubic_roots(&g) {
            let mut a: [[C64; 7]; 7] = std::array::from_fn(|i| {
                std::array::from_fn(|j| {
                    C64::new(f64::from(i == j), 0.0) * s - C64::new(l[i][j], 0.0)
                })
            });
            let scale: f64 = a
                .iter()
                .map(|r| r.iter().map(|z| z.abs()).sum::<f64>())
                .product();
            let mut det = C64::new(1.0, 0.0);
            for k in 0..7 {
                let p = (k..7)
                    .max_by(|&x, &y| a[x][k].abs().total_cmp(&a[y][k].abs()))
                    .unwrap_or(k);
                a.swap(k, p);
                det = det * a[k][k];
                let pivot = a[k];
                for row in a.iter_mut().skip(k + 1) {
                    let f = row[k] / pivot[k];
                    for (x, p) in row.iter_mut().zip(pivot).skip(k) {
                        *x = *x - f * p;
                    }
                }
            }
            assert!(
                det.abs() < 1e-9 * scale,
                "root {s:?}: det {} of scale {scale}",
                det.abs()
            );
        }
    }
}
