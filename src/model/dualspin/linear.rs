//! Linearization about steady spin (`docs/dualspin.md` §3b) and the integrator's step bound (§7).
//!
//! Role: the complex cubic whose three roots (with their conjugates) are the eigenvalues of the
//! linearized coning/bending system, the dominant root's time constant `T_lin` and period `P_lin`
//! that set the simulation horizon and sample grid (§6), and `s_bound`, a cheap upper bound on the
//! largest eigenvalue magnitude that sets the RK4 step (§7).
//!
//! Units: nondimensional (`J = 1`, `Omega = 1`); roots in units of Omega, times in units of tau.
//! Host-side f64 only: nothing here runs in a kernel, so it may use `/`, `sqrt` and iteration.
//! It must not do I/O or validate inputs.

use super::energy_sink::lambda;
use super::eom::Groups;
use std::f64::consts::PI;
use std::ops::{Add, Div, Mul, Sub};

/// A complex number, just enough for a cubic with complex coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct C64 {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl C64 {
    /// `re + i im`.
    pub const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }

    /// The modulus `|z|`.
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
}

impl Add for C64 {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
}

impl Sub for C64 {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
}

impl Mul for C64 {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}

impl Div for C64 {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        let d = o.re * o.re + o.im * o.im;
        Self::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
}

/// The dominant mode of the linearized system: the root with the largest real part (§3b).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearMode {
    /// The exponent `s` of `e^{s tau}`.
    pub root: C64,
    /// `-1 / Re(s)` (tau): positive for decay, negative for growth, infinite when neutral.
    pub t_lin: f64,
    /// `2 pi / |Im(s)|` (tau), the C-frame period of that mode.
    pub p_lin: f64,
}

/// `I_b = beta2 (1 - beta2) - gamma`, the free-free bending inertia (§2); positive when admissible.
pub fn bending_inertia(g: &Groups) -> f64 {
    g.beta2 * (1.0 - g.beta2) - g.gamma
}

/// Coefficients `[c0, c1, c2, c3]` (constant term first) of the cubic of §3b,
/// `(s - i lam)[(beta2 - gamma) s² + (eta + i G') s + sigma - K'] - (beta2 s + i E)(beta2 s² + i G s - K)`,
/// formed by multiplying the factors out so that the printed form is the only transcription.
pub fn cubic_coefficients(g: &Groups) -> [C64; 4] {
    let q = g.r + g.rho;
    let p = 1.0 + g.rho;
    let b2g = g.beta2 - g.gamma;
    let k = g.beta2 * q * q - g.beta1 * p * q;
    let k_p = b2g * q * q - g.beta1 * p * q;
    let gy = 2.0 * g.beta2 * q - g.beta1 * p;
    let gy_p = 2.0 * b2g * q - g.beta1 * p;
    let e = g.beta2 * q - g.beta1 * p;
    let left = mul_poly(
        &[C64::new(0.0, -lambda(g)), C64::new(1.0, 0.0)],
        &[
            C64::new(g.sigma - k_p, 0.0),
            C64::new(g.eta, gy_p),
            C64::new(b2g, 0.0),
        ],
    );
    let right = mul_poly(
        &[C64::new(0.0, e), C64::new(g.beta2, 0.0)],
        &[C64::new(-k, 0.0), C64::new(0.0, gy), C64::new(g.beta2, 0.0)],
    );
    std::array::from_fn(|i| left[i] - right[i])
}

/// Product of a linear and a quadratic polynomial, constant terms first.
fn mul_poly(a: &[C64; 2], b: &[C64; 3]) -> [C64; 4] {
    let z = C64::new(0.0, 0.0);
    let mut out = [z; 4];
    for (i, &ai) in a.iter().enumerate() {
        for (j, &bj) in b.iter().enumerate() {
            out[i + j] = out[i + j] + ai * bj;
        }
    }
    out
}

/// Horner evaluation of `sum c_i z^i` and its derivative.
fn eval_poly(c: &[C64; 4], z: C64) -> (C64, C64) {
    let mut v = c[3];
    let mut dv = C64::new(0.0, 0.0);
    for &ci in c[..3].iter().rev() {
        dv = dv * z + v;
        v = v * z + ci;
    }
    (v, dv)
}

/// The three roots of the cubic of §3b, by Durand-Kerner iteration polished with two Newton steps.
///
/// The leading coefficient is `I_b > 0`, so the monic form is well defined for admissible groups.
pub fn cubic_roots(g: &Groups) -> [C64; 3] {
    let c = cubic_coefficients(g);
    let lead = c[3];
    let monic: [C64; 4] = std::array::from_fn(|i| c[i] / lead);
    let radius = 1.0 + monic[..3].iter().map(|z| z.abs()).fold(0.0, f64::max);
    let seed = C64::new(0.4, 0.9);
    let mut z = [
        C64::new(radius, 0.0),
        C64::new(radius, 0.0) * seed,
        C64::new(radius, 0.0) * seed * seed,
    ];
    for _ in 0..500 {
        let mut moved = 0.0_f64;
        for i in 0..3 {
            let (v, _) = eval_poly(&monic, z[i]);
            let den = (0..3)
                .filter(|&j| j != i)
                .fold(C64::new(1.0, 0.0), |d, j| d * (z[i] - z[j]));
            let step = v / den;
            z[i] = z[i] - step;
            moved = moved.max(step.abs() / (1.0 + z[i].abs()));
        }
        if moved < 1e-15 {
            break;
        }
    }
    z.map(|zi| polish(&monic, zi))
}

/// Two Newton steps on the monic cubic, which recover the last digits of a simple root.
fn polish(c: &[C64; 4], mut z: C64) -> C64 {
    for _ in 0..2 {
        let (v, dv) = eval_poly(c, z);
        if dv.abs() > 0.0 {
            z = z - v / dv;
        }
    }
    z
}

/// The root with the largest real part and its `T_lin`, `P_lin` (§3b): what a long run measures.
pub fn dominant_mode(g: &Groups) -> LinearMode {
    let roots = cubic_roots(g);
    let root = roots
        .into_iter()
        .fold(roots[0], |best, z| if z.re > best.re { z } else { best });
    LinearMode {
        root,
        t_lin: -1.0 / root.re,
        p_lin: 2.0 * PI / root.im.abs(),
    }
}

/// `s_bound = (eta + Gy)/I_b + sqrt(sigma/I_b) + |lam| + |rho|` (§7), an upper bound on the
/// largest |eigenvalue|; the usual limit is the overdamped bending mode `s ≈ -eta/I_b`.
pub fn s_bound(g: &Groups) -> f64 {
    let ib = bending_inertia(g);
    let gy = g.beta1 * (1.0 - g.r).abs()
        + 2.0 * g.beta2 * (g.rho.abs() + g.r.abs())
        + (g.alpha - g.beta1) * g.rho.abs();
    (g.eta + gy) / ib + (g.sigma / ib).sqrt() + lambda(g).abs() + g.rho.abs()
}

#[cfg(test)]
mod tests {
    use super::super::energy_sink::cap_lambda;
    use super::super::eom::{Dynamics, ExactModel};
    use super::super::golden::CASES;
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn dominant_mode_matches_the_golden_t_lin_and_p_lin() {
        for c in CASES.iter() {
            let m = dominant_mode(&c.groups);
            assert!(
                rel(m.t_lin, c.t_lin) < 1e-8,
                "{}: T_lin {} vs {}",
                c.id,
                m.t_lin,
                c.t_lin
            );
            assert!(
                rel(m.p_lin, c.p_lin) < 1e-8,
                "{}: P_lin {} vs {}",
                c.id,
                m.p_lin,
                c.p_lin
            );
        }
    }

    #[test]
    fn roots_solve_the_cubic() {
        for c in CASES.iter() {
            let coef = cubic_coefficients(&c.groups);
            let scale = coef.iter().map(|z| z.abs()).fold(0.0, f64::max);
            for z in cubic_roots(&c.groups) {
                let (v, _) = eval_poly(&coef, z);
                let size = scale * (1.0 + z.abs()).powi(3);
                assert!(
                    v.abs() < 1e-14 * size,
                    "{}: residual {:e} at {z:?}",
                    c.id,
                    v.abs()
                );
            }
        }
    }

    /// The cubic against the exact model: each root must make `det(Jac - s I)` vanish, where Jac
    /// is the central-difference Jacobian of [`ExactModel`] in `(th2, th3, u2, u3, u4, u5)` at
    /// steady spin (u1 decouples at first order, §3b).
    #[test]
    fn roots_are_eigenvalues_of_the_exact_model() {
        for c in CASES.iter() {
            let jac = jacobian(&c.groups);
            for s in cubic_roots(&c.groups) {
                let off = C64::new(s.re + 0.05 * s.abs(), s.im);
                let ratio = det6(&jac, s).abs() / det6(&jac, off).abs();
                assert!(ratio < 1e-7, "{}: det ratio {ratio:e} at root {s:?}", c.id);
            }
        }
    }

    fn jacobian(g: &Groups) -> [[f64; 6]; 6] {
        let model = ExactModel::new(g);
        let idx = [0, 1, 3, 4, 5, 6];
        let mut jac = [[0.0; 6]; 6];
        let d = 1e-6;
        for (col, &j) in idx.iter().enumerate() {
            let mut xp = [0.0, 0.0, g.rho, 0.0, 0.0, 0.0, 0.0];
            let mut xm = xp;
            xp[j] += d;
            xm[j] -= d;
            let (fp, fm) = (model.rhs(&xp), model.rhs(&xm));
            for (row, &i) in idx.iter().enumerate() {
                jac[row][col] = (fp[i] - fm[i]) / (2.0 * d);
            }
        }
        jac
    }

    /// `det(a - s I)` by Gaussian elimination with partial pivoting in complex arithmetic.
    #[expect(clippy::needless_range_loop, reason = "textbook elimination")]
    fn det6(a: &[[f64; 6]; 6], s: C64) -> C64 {
        let mut m: [[C64; 6]; 6] = std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                C64::new(a[i][j], 0.0) - if i == j { s } else { C64::new(0.0, 0.0) }
            })
        });
        let mut det = C64::new(1.0, 0.0);
        for k in 0..6 {
            let p = (k..6).fold(k, |p, i| if m[i][k].abs() > m[p][k].abs() { i } else { p });
            if p != k {
                m.swap(p, k);
                det = C64::new(0.0, 0.0) - det;
            }
            det = det * m[k][k];
            for i in k + 1..6 {
                let l = m[i][k] / m[k][k];
                for j in k..6 {
                    m[i][j] = m[i][j] - l * m[k][j];
                }
            }
        }
        det
    }

    #[test]
    fn stiff_bushing_leaves_a_root_at_i_lambda() {
        let g = Groups {
            sigma: CASES[1].groups.sigma * 1e4,
            eta: CASES[1].groups.eta * 1e4,
            ..CASES[1].groups
        };
        let lam = lambda(&g);
        let near = cubic_roots(&g)
            .into_iter()
            .map(|z| (z - C64::new(0.0, lam)).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            near < 1e-4 * lam.abs(),
            "closest root is {near:e} from i lambda"
        );
    }

    #[test]
    fn s_bound_bounds_every_root() {
        for c in CASES.iter() {
            let bound = s_bound(&c.groups);
            for z in cubic_roots(&c.groups) {
                assert!(
                    z.abs() <= bound,
                    "{}: |s| = {} > s_bound = {bound}",
                    c.id,
                    z.abs()
                );
            }
        }
    }

    #[test]
    fn eq_4_groups_match_the_golden_analytic_block() {
        for c in CASES.iter() {
            assert!(rel(lambda(&c.groups), c.lambda) < 1e-12, "{}: lambda", c.id);
            assert!(
                rel(cap_lambda(&c.groups), c.cap_lambda) < 1e-12,
                "{}: Lambda",
                c.id
            );
        }
    }
}
