//! FORM and SORM: the design point `u*` (the failure point nearest the origin of the standard
//! space) by the improved Hasofer-Lind-Rackwitz-Fiessler iteration (Zhang and Der Kiureghian
//! 1997) with central finite-difference gradients, the reliability index `beta`, `P_FORM =
//! Phi(-beta)`, the importance factors `alpha_i^2`, and the curvatures at `u*` for SORM
//! (Breitung 1984; Hohenbichler and Rackwitz 1988).
//!
//! Step and convergence rule: gradients by central differences with step `h` (default 1e-5,
//! the standard space's unit being one standard deviation); the Hessian by second differences
//! with step `100 h`. The iteration stops when `|g(u)| <= tol |g(0)|` and the last step moved
//! `u` by at most `tol max(1, |u|)`; a line search on the merit function `|u|^2 / 2 + c |g|`
//! keeps HL-RF from cycling on a curved surface.

use super::{dot, norm};
use crate::sampling::copula::symmetric_eigen;
use crate::sampling::dist::{normal_cdf, normal_pdf};

/// How FORM iterates.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FormOptions {
    /// Largest number of HL-RF iterations.
    pub max_iterations: u32,
    /// Relative tolerance of the convergence rule.
    pub tolerance: f64,
    /// Finite-difference step in the standard space.
    pub step: f64,
    /// Also compute the curvatures and the SORM probabilities.
    pub sorm: bool,
}

impl Default for FormOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            tolerance: 1e-10,
            step: 1e-5,
            sorm: false,
        }
    }
}

/// What FORM found.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FormResult {
    /// The convergence rule held; when false, `message` says why and the rest is the last
    /// iterate, not a design point.
    pub converged: bool,
    pub message: Option<String>,
    pub iterations: u32,
    /// Limit-state evaluations (FORM and SORM together).
    pub evaluations: u64,
    /// `g` at the origin (the median input point) and at `u*`.
    pub g_origin: f64,
    pub g_design: f64,
    /// `|u*|`, negative when the origin itself fails.
    pub beta: f64,
    /// `Phi(-beta)`.
    pub p_form: f64,
    /// The design point in the standard space.
    pub design_point: Vec<f64>,
    /// The unit normal `-grad g / |grad g|` at `u*`, pointing into the failure domain.
    pub alpha: Vec<f64>,
    /// `alpha_i^2`: each input's share of the variance of the linearized margin.
    pub importance: Vec<f64>,
    pub sorm: Option<SormResult>,
}

/// SORM from the principal curvatures at the design point.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SormResult {
    /// Principal curvatures of the limit-state surface at `u*`, ascending; positive where the
    /// surface bends away from the origin (a smaller failure domain than the tangent plane's).
    pub curvatures: Vec<f64>,
    /// Breitung's asymptotic formula; `None` where a `1 + beta kappa` is not positive.
    pub p_breitung: Option<f64>,
    /// Hohenbichler and Rackwitz's; `None` where a factor is not positive.
    pub p_hohenbichler: Option<f64>,
}

/// A limit-state function of the standard space, counted.
struct Counted<'a, E> {
    g: &'a mut dyn FnMut(&[f64]) -> Result<f64, E>,
    calls: u64,
}

impl<E> Counted<'_, E> {
    fn at(&mut self, u: &[f64]) -> Result<f64, E> {
        self.calls += 1;
        (self.g)(u)
    }

    fn gradient(&mut self, u: &[f64], h: f64) -> Result<Vec<f64>, E> {
        let mut v = u.to_vec();
        let mut grad = vec![0.0; u.len()];
        for i in 0..u.len() {
            v[i] = u[i] + h;
            let up = self.at(&v)?;
            v[i] = u[i] - h;
            let down = self.at(&v)?;
            v[i] = u[i];
            grad[i] = (up - down) / (2.0 * h);
        }
        Ok(grad)
    }

    fn hessian(&mut self, u: &[f64], g0: f64, h: f64) -> Result<Vec<f64>, E> {
        let d = u.len();
        let mut hess = vec![0.0; d * d];
        let mut v = u.to_vec();
        for i in 0..d {
            v[i] = u[i] + h;
            let up = self.at(&v)?;
            v[i] = u[i] - h;
            let down = self.at(&v)?;
            v[i] = u[i];
            hess[i * d + i] = (up - 2.0 * g0 + down) / (h * h);
            for j in 0..i {
                let mut corner = |si: f64, sj: f64| {
                    let mut w = u.to_vec();
                    w[i] += si * h;
                    w[j] += sj * h;
                    self.at(&w)
                };
                let x = corner(1.0, 1.0)? - corner(1.0, -1.0)? - corner(-1.0, 1.0)?
                    + corner(-1.0, -1.0)?;
                hess[i * d + j] = x / (4.0 * h * h);
                hess[j * d + i] = hess[i * d + j];
            }
        }
        Ok(hess)
    }
}

/// FORM (and SORM where `opts.sorm`) of the limit state `g` over `d` standard coordinates,
/// failure where `g <= 0`. Errors of `g` (a backend failure) end it.
pub fn form<E>(
    d: usize,
    g: &mut dyn FnMut(&[f64]) -> Result<f64, E>,
    opts: &FormOptions,
) -> Result<FormResult, E> {
    let mut g = Counted { g, calls: 0 };
    let h = opts.step;
    let mut u = vec![0.0; d];
    let g_origin = g.at(&u)?;
    let scale = if g_origin != 0.0 { g_origin.abs() } else { 1.0 };
    let mut gu = g_origin;
    let mut grad = g.gradient(&u, h)?;
    let (mut converged, mut message, mut iterations) = (false, None, 0);
    while iterations < opts.max_iterations {
        iterations += 1;
        let n = norm(&grad);
        if n == 0.0 || !n.is_finite() || !gu.is_finite() {
            message = Some(format!(
                "the margin or its gradient is not usable at iteration {iterations} (g = {gu}, |grad g| = {n})"
            ));
            break;
        }
        // HL-RF: the foot of the perpendicular from the origin on the linearized surface.
        let t = (dot(&grad, &u) - gu) / (n * n);
        let dir: Vec<f64> = grad.iter().zip(&u).map(|(gi, ui)| t * gi - ui).collect();
        let target = norm(&u.iter().zip(&dir).map(|(a, b)| a + b).collect::<Vec<_>>());
        let c = 2.0
            * (norm(&u) / n)
                .max(if gu != 0.0 {
                    0.5 * target * target / gu.abs()
                } else {
                    0.0
                })
                .max(1.0 / n);
        let merit = |v: &[f64], gv: f64| 0.5 * dot(v, v) + c * gv.abs();
        let m0 = merit(&u, gu);
        let mut lambda = 1.0;
        let (next, g_next) = loop {
            let v: Vec<f64> = u.iter().zip(&dir).map(|(a, b)| a + lambda * b).collect();
            let gv = g.at(&v)?;
            if merit(&v, gv) < m0 || lambda < 1e-12 {
                break (v, gv);
            }
            lambda *= 0.5;
        };
        let moved = lambda * norm(&dir);
        u = next;
        gu = g_next;
        grad = g.gradient(&u, h)?;
        if gu.abs() <= opts.tolerance * scale && moved <= opts.tolerance * norm(&u).max(1.0) {
            converged = true;
            break;
        }
    }
    if !converged && message.is_none() {
        message = Some(format!(
            "no convergence in {} iterations (|g| = {:.3e}, |u| = {:.6})",
            opts.max_iterations,
            gu.abs(),
            norm(&u)
        ));
    }
    let n = norm(&grad);
    let alpha: Vec<f64> = grad.iter().map(|x| -x / n).collect();
    let beta = if g_origin < 0.0 { -norm(&u) } else { norm(&u) };
    let sorm = if opts.sorm && converged && d > 1 {
        let hess = g.hessian(&u, gu, 100.0 * h)?;
        Some(sorm(beta, &alpha, &hess, n))
    } else {
        None
    };
    Ok(FormResult {
        converged,
        message,
        iterations,
        evaluations: g.calls,
        g_origin,
        g_design: gu,
        beta,
        p_form: normal_cdf(-beta),
        importance: alpha.iter().map(|a| a * a).collect(),
        design_point: u,
        alpha,
        sorm,
    })
}

/// The curvatures of the surface at the design point: the Hessian over `|grad g|`, in the
/// tangent plane (an orthonormal basis completing `alpha`), and the SORM formulas.
fn sorm(beta: f64, alpha: &[f64], hess: &[f64], grad_norm: f64) -> SormResult {
    let d = alpha.len();
    // Gram-Schmidt on the unit vectors, leaving out the one most aligned with alpha.
    let skip = (0..d)
        .max_by(|&a, &b| alpha[a].abs().total_cmp(&alpha[b].abs()))
        .expect("invariant: d > 1");
    let mut basis: Vec<Vec<f64>> = vec![alpha.to_vec()];
    for e in (0..d).filter(|&e| e != skip) {
        let mut v = vec![0.0; d];
        v[e] = 1.0;
        for b in &basis {
            let p = dot(&v, b);
            v.iter_mut().zip(b).for_each(|(x, y)| *x -= p * y);
        }
        let n = norm(&v);
        basis.push(v.into_iter().map(|x| x / n).collect());
    }
    let tangent = &basis[1..];
    let m = d - 1;
    let mut b = vec![0.0; m * m];
    for (i, qi) in tangent.iter().enumerate() {
        let hq: Vec<f64> = (0..d).map(|r| dot(&hess[r * d..(r + 1) * d], qi)).collect();
        for (j, qj) in tangent.iter().enumerate() {
            b[i * m + j] = dot(qj, &hq) / grad_norm;
        }
    }
    let mut curvatures = symmetric_eigen(&b, m).0;
    curvatures.sort_by(f64::total_cmp);
    let p1 = normal_cdf(-beta);
    let product = |f: &dyn Fn(f64) -> f64| -> Option<f64> {
        curvatures
            .iter()
            .map(|&k| f(k))
            .try_fold(1.0, |acc, x| (x > 0.0).then(|| acc / x.sqrt()))
    };
    let psi = normal_pdf(beta) / p1;
    SormResult {
        p_breitung: product(&|k| 1.0 + beta * k).map(|f| p1 * f),
        p_hohenbichler: product(&|k| 1.0 + psi * k).map(|f| p1 * f),
        curvatures,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    fn run(d: usize, g: impl Fn(&[f64]) -> f64, sorm: bool) -> FormResult {
        let mut f = |u: &[f64]| Ok::<f64, Infallible>(g(u));
        let opts = FormOptions {
            sorm,
            ..FormOptions::default()
        };
        match form(d, &mut f, &opts) {
            Ok(r) => r,
            Err(e) => match e {},
        }
    }

    #[test]
    fn a_linear_margin_gives_its_distance_and_direction() {
        // g = 3 - (u0 + 2 u1 + 2 u2) / 3: the plane at distance 3 with normal (1, 2, 2)/3.
        let r = run(3, |u| 3.0 - (u[0] + 2.0 * u[1] + 2.0 * u[2]) / 3.0, false);
        assert!(r.converged, "{:?}", r.message);
        assert!((r.beta - 3.0).abs() < 1e-9, "beta {}", r.beta);
        // Phi(-3) = 1.3498980316300946e-3 (scipy.stats.norm.sf(3)).
        assert!(
            (r.p_form / 1.349_898_031_630_094_6e-3 - 1.0).abs() < 1e-12,
            "{}",
            r.p_form
        );
        for (a, want) in r.importance.iter().zip([1.0 / 9.0, 4.0 / 9.0, 4.0 / 9.0]) {
            assert!((a - want).abs() < 1e-9, "{:?}", r.importance);
        }
        for (x, want) in r.design_point.iter().zip([1.0, 2.0, 2.0]) {
            assert!((x - want).abs() < 1e-8, "{:?}", r.design_point);
        }
    }

    #[test]
    fn a_failing_origin_gives_a_negative_index() {
        // g = u - 1.5 fails below 1.5, the origin with it: P = Phi(1.5) = Phi(-beta).
        let r = run(1, |u| u[0] - 1.5, false);
        assert!(r.converged && (r.beta + 1.5).abs() < 1e-9, "{r:?}");
        assert!(
            (r.p_form - 0.933_192_798_731_141_9).abs() < 1e-14,
            "{}",
            r.p_form
        );
    }

    #[test]
    fn curvatures_and_sorm_of_a_paraboloid() {
        // g = beta - u2 + (k0 u0^2 + k1 u1^2) / 2: design point (0, 0, beta), curvatures k0, k1.
        let (beta, k0, k1) = (3.0, 0.2, -0.1);
        let r = run(
            3,
            |u| beta - u[2] + 0.5 * (k0 * u[0] * u[0] + k1 * u[1] * u[1]),
            true,
        );
        assert!(r.converged && (r.beta - beta).abs() < 1e-8, "{r:?}");
        let s = r.sorm.expect("SORM asked");
        assert!(
            (s.curvatures[0] - k1).abs() < 1e-5 && (s.curvatures[1] - k0).abs() < 1e-5,
            "{:?}",
            s.curvatures
        );
        let p1 = normal_cdf(-beta);
        let breitung = p1 / ((1.0 + beta * k0) * (1.0 + beta * k1)).sqrt();
        let b = s.p_breitung.expect("factors positive");
        assert!((b / breitung - 1.0).abs() < 1e-5, "{b} against {breitung}");
        let psi = normal_pdf(beta) / p1;
        let hr = p1 / ((1.0 + psi * k0) * (1.0 + psi * k1)).sqrt();
        let h = s.p_hohenbichler.expect("factors positive");
        assert!((h / hr - 1.0).abs() < 1e-5, "{h} against {hr}");
    }

    #[test]
    fn a_curved_surface_converges_where_plain_hl_rf_needs_the_line_search() {
        // g = 0.1 (u0 - u1)^2 - (u0 + u1)/sqrt 2 + 2.5: symmetric, design point on the
        // diagonal at distance 2.5 (the curvature there is positive).
        let r = run(
            2,
            |u| 0.1 * (u[0] - u[1]).powi(2) - (u[0] + u[1]) / 2f64.sqrt() + 2.5,
            false,
        );
        assert!(r.converged, "{:?}", r.message);
        assert!((r.beta - 2.5).abs() < 1e-7, "beta {}", r.beta);
    }

    #[test]
    fn no_convergence_is_reported() {
        let r = run(1, |u| 1.0 + u[0] * u[0], false);
        assert!(!r.converged && r.message.is_some(), "{r:?}");
    }
}
