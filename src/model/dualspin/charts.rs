//! Stability charts of Eq. (6), the paper's Figs. 2-4: region types over (alpha, rho) for one
//! beta1, comparing a platform-mounted dissipator (r = 0) with a rotor-mounted one (r = 1).
//!
//! Eq. (6) predicts decaying coning (T > 0) where `S_r = (alpha rho + beta1) lambda_r > 0`, with
//! `lambda_r = rho (alpha - 1) + beta1 - r` (Eq. 4). For fixed alpha each factor is linear in rho,
//! so every boundary is a curve `rho = c / (alpha - p)` and the regions between the curves can
//! be drawn exactly rather than as pixels (design notes §8).
//!
//! Eq. (6) is an energy-sink estimate and is reliable only where |T| >> P; the Monte Carlo
//! classifies stability from the simulation or the cubic, not from these charts.
//!
//! Pure computation: the regions, curves and grid come back as data; `report::chart` draws
//! them.

use super::energy_sink;
use super::eom::Groups;
use std::fmt;

/// Upper end of the paper's alpha interval (beta1, 2): I/J < 2 for any axisymmetric body.
pub const ALPHA_MAX: f64 = 2.0;
/// The rho range of the charts; the paper's is unbounded.
pub const DEFAULT_RHO_RANGE: (f64, f64) = (-4.0, 4.0);
/// Grid sizes allowed per axis.
pub const GRID_SIZES: std::ops::RangeInclusive<usize> = 2..=2000;

/// The paper's alpha interval (beta1, 2); I > B1 gives alpha > beta1.
pub fn default_alpha_range(beta1: f64) -> (f64, f64) {
    (beta1, ALPHA_MAX)
}

/// Region type of a chart point: which dissipator placements Eq. (6) calls stable.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum RegionType {
    /// S_0 or S_1 is exactly zero.
    Boundary = 0,
    /// Stable for r = 0 and for r = 1.
    I = 1,
    /// Stable for r = 1 only.
    II = 2,
    /// Stable for r = 0 only.
    III = 3,
    /// Unstable for r = 0 and for r = 1.
    IV = 4,
}

impl RegionType {
    /// The four proper types, in order.
    pub const REGIONS: [RegionType; 4] = [
        RegionType::I,
        RegionType::II,
        RegionType::III,
        RegionType::IV,
    ];

    /// The integer used in CSV output.
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// Type from the three factors of S_0 and S_1. Signs are compared instead of multiplying,
    /// so two tiny factors cannot underflow into a false boundary. NaN counts as undetermined.
    fn from_factors(axial: f64, lambda0: f64, lambda1: f64) -> RegionType {
        if [axial, lambda0, lambda1]
            .iter()
            .any(|v| v.is_nan() || *v == 0.0)
        {
            return RegionType::Boundary;
        }
        let stable0 = (axial > 0.0) == (lambda0 > 0.0);
        let stable1 = (axial > 0.0) == (lambda1 > 0.0);
        match (stable0, stable1) {
            (true, true) => RegionType::I,
            (false, true) => RegionType::II,
            (true, false) => RegionType::III,
            (false, false) => RegionType::IV,
        }
    }
}

/// The region type of Eq. (6) at (alpha, beta1, rho), in f64: the signs of `S_0` and `S_1`.
/// Eq. 7 is its rho = 0 row (a despun platform): type I for beta1 > 1, III for
/// beta1 < 1. Inputs are not validated; a NaN gives [`RegionType::Boundary`].
pub fn classify(alpha: f64, beta1: f64, rho: f64) -> RegionType {
    // Eq. 4's lambda_r; the groups it does not read are 0.
    let lambda = |r: f64| {
        energy_sink::lambda(&Groups {
            alpha,
            beta1,
            beta2: 0.0,
            gamma: 0.0,
            rho,
            r,
            sigma: 0.0,
            eta: 0.0,
        })
    };
    // Eq. 6 for r = 0 and r = 1 (Eq. 7 at rho = 0).
    RegionType::from_factors(alpha * rho + beta1, lambda(0.0), lambda(1.0))
}

/// A chart input that is out of range.
#[derive(Clone, Debug, PartialEq)]
pub enum ChartError {
    /// beta1 must be finite with 0 < beta1 < 2.
    Beta1(f64),
    /// A range must be finite with lo < hi.
    Range {
        field: &'static str,
        lo: f64,
        hi: f64,
    },
    /// A grid size must lie in [`GRID_SIZES`].
    GridSize { field: &'static str, value: usize },
}

impl fmt::Display for ChartError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ChartError::Beta1(v) => write!(
                f,
                "beta1 = {v}: must be finite with 0 < beta1 < 2 (so that the alpha interval \
                 (beta1, 2) is not empty)"
            ),
            ChartError::Range { field, lo, hi } => {
                write!(f, "{field} = ({lo}, {hi}): must be finite with lo < hi")
            }
            ChartError::GridSize { field, value } => write!(
                f,
                "{field} = {value}: must be in {}..={}",
                GRID_SIZES.start(),
                GRID_SIZES.end()
            ),
        }
    }
}

impl std::error::Error for ChartError {}

/// One of the three curves where S_0 or S_1 changes sign.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundaryLine {
    /// alpha rho + beta1 = 0: the axial angular momentum I ω1 + B1 Ω vanishes.
    AxialMomentum,
    /// lambda_0 = 0: a platform-mounted bushing (r = 0) is not flexed.
    Lambda0,
    /// lambda_1 = 0: a rotor-mounted bushing (r = 1) is not flexed.
    Lambda1,
}

impl BoundaryLine {
    pub const ALL: [BoundaryLine; 3] = [
        BoundaryLine::AxialMomentum,
        BoundaryLine::Lambda0,
        BoundaryLine::Lambda1,
    ];

    /// The curve as rho = c / (alpha - p).
    fn hyperbola(self, beta1: f64) -> Hyperbola {
        match self {
            BoundaryLine::AxialMomentum => Hyperbola { c: -beta1, p: 0.0 },
            BoundaryLine::Lambda0 => Hyperbola { c: -beta1, p: 1.0 },
            BoundaryLine::Lambda1 => Hyperbola {
                c: 1.0 - beta1,
                p: 1.0,
            },
        }
    }
}

/// One piece of a boundary line, a polyline of (alpha, rho) points inside the chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub line: BoundaryLine,
    pub points: Vec<(f64, f64)>,
}

/// rho (alpha - p) = c. For c = 0 (lambda_1 at beta1 = 1) that is the line rho = 0 together
/// with the vertical line alpha = p.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Hyperbola {
    c: f64,
    p: f64,
}

impl Hyperbola {
    fn rho(self, alpha: f64) -> f64 {
        if self.c == 0.0 {
            0.0
        } else {
            self.c / (alpha - self.p)
        }
    }

    /// Where the curve reaches rho = level.
    fn alpha_at(self, level: f64) -> Option<f64> {
        (self.c != 0.0 && level != 0.0).then(|| self.p + self.c / level)
    }

    /// Where two curves meet.
    fn crossing(self, other: Hyperbola) -> Option<f64> {
        (self.c != other.c).then(|| (self.c * other.p - other.c * self.p) / (self.c - other.c))
    }
}

/// Samples per curve over the whole alpha range; about one per pixel.
const CURVE_SAMPLES: f64 = 600.0;

/// A validated chart rectangle for one beta1.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Domain {
    beta1: f64,
    alpha: (f64, f64),
    rho: (f64, f64),
}

impl Domain {
    fn new(beta1: f64, alpha: (f64, f64), rho: (f64, f64)) -> Result<Self, ChartError> {
        if !(beta1 > 0.0 && beta1 < ALPHA_MAX) {
            return Err(ChartError::Beta1(beta1));
        }
        for (field, (lo, hi)) in [("alpha_range", alpha), ("rho_range", rho)] {
            if !(lo.is_finite() && hi.is_finite() && lo < hi && (hi - lo).is_finite()) {
                return Err(ChartError::Range { field, lo, hi });
            }
        }
        Ok(Domain { beta1, alpha, rho })
    }

    fn hyperbolas(&self) -> [Hyperbola; 3] {
        BoundaryLine::ALL.map(|l| l.hyperbola(self.beta1))
    }

    /// Splits the alpha range where a curve has its pole, crosses the rho range's edge, or
    /// meets another curve. Inside each slab every curve is either inside the rho range
    /// throughout or outside throughout, and the curves keep their order.
    fn slabs(&self) -> Vec<(f64, f64)> {
        let (lo, hi) = self.alpha;
        let hs = self.hyperbolas();
        let mut cuts = vec![lo, hi];
        for (k, h) in hs.iter().enumerate() {
            cuts.push(h.p);
            cuts.extend(h.alpha_at(self.rho.0));
            cuts.extend(h.alpha_at(self.rho.1));
            cuts.extend(hs[k + 1..].iter().filter_map(|g| h.crossing(*g)));
        }
        cuts.retain(|c| *c >= lo && *c <= hi);
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        cuts.windows(2).map(|w| (w[0], w[1])).collect()
    }

    /// Sample alphas over [a, b], ends included, each `a + k (b - a) / n`.
    fn samples(&self, a: f64, b: f64) -> Vec<f64> {
        let n = (CURVE_SAMPLES * (b - a) / (self.alpha.1 - self.alpha.0))
            .ceil()
            .max(1.0) as usize;
        (0..=n)
            .map(|k| {
                if k == n {
                    b
                } else {
                    a + (k as f64 * (b - a)) / n as f64
                }
            })
            .collect()
    }

    fn inside(&self, rho: f64) -> bool {
        rho > self.rho.0 && rho < self.rho.1
    }

    fn curves(&self) -> Vec<Curve> {
        let slabs = self.slabs();
        let mut out = Vec::new();
        for line in BoundaryLine::ALL {
            let h = line.hyperbola(self.beta1);
            let mut run: Vec<(f64, f64)> = Vec::new();
            for &(a, b) in &slabs {
                if self.inside(h.rho(0.5 * (a + b))) {
                    // Consecutive slabs share an end; keep it once.
                    let skip = usize::from(run.last().is_some_and(|&(al, _)| al == a));
                    run.extend(
                        self.samples(a, b)
                            .into_iter()
                            .skip(skip)
                            .map(|al| (al, h.rho(al).clamp(self.rho.0, self.rho.1))),
                    );
                } else if !run.is_empty() {
                    out.push(Curve {
                        line,
                        points: std::mem::take(&mut run),
                    });
                }
            }
            if !run.is_empty() {
                out.push(Curve { line, points: run });
            }
            if h.c == 0.0 && h.p > self.alpha.0 && h.p < self.alpha.1 {
                out.push(Curve {
                    line,
                    points: vec![(h.p, self.rho.0), (h.p, self.rho.1)],
                });
            }
        }
        out
    }

    /// The chart cut into exact polygons of one type each: per slab, the bands between
    /// consecutive curves (and the rho range's edges), bounded by the sampled curves.
    fn regions(&self) -> Vec<(RegionType, Vec<(f64, f64)>)> {
        #[derive(Clone, Copy)]
        enum Bound {
            Edge(f64),
            Curve(Hyperbola),
        }
        let (lo, hi) = self.rho;
        let at = |b: Bound, alpha: f64| match b {
            Bound::Edge(r) => r,
            Bound::Curve(h) => h.rho(alpha).clamp(lo, hi),
        };
        let mut out = Vec::new();
        for (a, b) in self.slabs() {
            let mid = 0.5 * (a + b);
            let mut inner: Vec<Hyperbola> = self
                .hyperbolas()
                .into_iter()
                .filter(|h| self.inside(h.rho(mid)))
                .collect();
            inner.sort_by(|g, h| g.rho(mid).total_cmp(&h.rho(mid)));
            let mut bounds = vec![Bound::Edge(lo)];
            bounds.extend(inner.into_iter().map(Bound::Curve));
            bounds.push(Bound::Edge(hi));
            let alphas = self.samples(a, b);
            for w in bounds.windows(2) {
                let (lower, upper) = (w[0], w[1]);
                let t = classify(mid, self.beta1, 0.5 * (at(lower, mid) + at(upper, mid)));
                if t == RegionType::Boundary {
                    continue;
                }
                let mut poly: Vec<(f64, f64)> =
                    alphas.iter().map(|&al| (al, at(lower, al))).collect();
                poly.extend(alphas.iter().rev().map(|&al| (al, at(upper, al))));
                out.push((t, poly));
            }
        }
        out
    }
}

/// A validated classification grid over one chart.
///
/// Samples are cell centres, `lo + (i + 1/2) (hi - lo) / n` computed from the index (never
/// accumulated) as the weighted mean `(lo (2n - 2i - 1) + hi (2i + 1)) / 2n`: the cells tile
/// the chart, the ends of an open interval such as alpha = beta1 are never sampled, and an odd
/// count puts a sample at the middle of the range, exactly 0 for a symmetric range such as
/// rho in -0.3..0.3 (`lo + ...` would leave 2^-56 there).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChartGrid {
    domain: Domain,
    n_alpha: usize,
    n_rho: usize,
}

fn cell_centre((lo, hi): (f64, f64), i: usize, n: usize) -> f64 {
    let (left, right) = ((2 * (n - i) - 1) as f64, (2 * i + 1) as f64);
    (lo * left + hi * right) / (2 * n) as f64
}

impl ChartGrid {
    /// # Errors
    /// [`ChartError`] naming the first bad input: beta1 outside (0, 2), a range that is not
    /// finite with lo < hi, or a size outside [`GRID_SIZES`].
    pub fn new(
        beta1: f64,
        alpha_range: (f64, f64),
        rho_range: (f64, f64),
        n_alpha: usize,
        n_rho: usize,
    ) -> Result<Self, ChartError> {
        let domain = Domain::new(beta1, alpha_range, rho_range)?;
        for (field, value) in [("n_alpha", n_alpha), ("n_rho", n_rho)] {
            if !GRID_SIZES.contains(&value) {
                return Err(ChartError::GridSize { field, value });
            }
        }
        Ok(ChartGrid {
            domain,
            n_alpha,
            n_rho,
        })
    }

    pub fn beta1(&self) -> f64 {
        self.domain.beta1
    }

    pub fn alpha_range(&self) -> (f64, f64) {
        self.domain.alpha
    }

    pub fn rho_range(&self) -> (f64, f64) {
        self.domain.rho
    }

    pub fn n_alpha(&self) -> usize {
        self.n_alpha
    }

    pub fn n_rho(&self) -> usize {
        self.n_rho
    }

    /// The chart cut into exact polygons of one type each (in (alpha, rho)); the grid's cells
    /// play no part.
    pub fn regions(&self) -> Vec<(RegionType, Vec<(f64, f64)>)> {
        self.domain.regions()
    }

    /// The boundary lines inside the chart, as in [`boundary_curves`].
    pub fn curves(&self) -> Vec<Curve> {
        self.domain.curves()
    }

    /// Centre of alpha cell `i` (for `i < n_alpha`).
    pub fn alpha(&self, i: usize) -> f64 {
        cell_centre(self.domain.alpha, i, self.n_alpha)
    }

    /// Centre of rho cell `j` (for `j < n_rho`).
    pub fn rho(&self, j: usize) -> f64 {
        cell_centre(self.domain.rho, j, self.n_rho)
    }

    /// Every cell as (alpha, rho, type), rho-major: index `j * n_alpha + i`.
    pub fn points(&self) -> Vec<(f64, f64, RegionType)> {
        let beta1 = self.domain.beta1;
        (0..self.n_rho)
            .flat_map(|j| {
                let rho = self.rho(j);
                (0..self.n_alpha).map(move |i| {
                    let alpha = self.alpha(i);
                    (alpha, rho, classify(alpha, beta1, rho))
                })
            })
            .collect()
    }
}

/// The classified grid as (alpha, rho, type), rho-major; see [`ChartGrid`] for the sampling.
///
/// # Errors
/// As [`ChartGrid::new`].
pub fn grid(
    beta1: f64,
    alpha_range: (f64, f64),
    rho_range: (f64, f64),
    n_alpha: usize,
    n_rho: usize,
) -> Result<Vec<(f64, f64, RegionType)>, ChartError> {
    Ok(ChartGrid::new(beta1, alpha_range, rho_range, n_alpha, n_rho)?.points())
}

/// The three boundaries inside the chart, as polylines sampled densely in alpha with exact end
/// points on the chart's edges. A line is split at its pole and where it leaves the rho range,
/// so one line may give several curves.
///
/// # Errors
/// As [`ChartGrid::new`], for beta1 and the ranges.
pub fn boundary_curves(
    beta1: f64,
    alpha_range: (f64, f64),
    rho_range: (f64, f64),
) -> Result<Vec<Curve>, ChartError> {
    Ok(Domain::new(beta1, alpha_range, rho_range)?.curves())
}

#[cfg(test)]
mod tests {
    use super::*;

    const BETAS: [f64; 3] = [0.75, 1.0, 1.25];
    /// Odd, so the rho = 0 row is sampled exactly.
    const NR: usize = 401;
    const NA: usize = 250;

    fn default_grid(beta1: f64) -> Vec<(f64, f64, RegionType)> {
        grid(beta1, default_alpha_range(beta1), DEFAULT_RHO_RANGE, NA, NR).expect("valid grid")
    }

    /// Eq. (6) as written: the sign pattern of the two products.
    fn expected_code(alpha: f64, beta1: f64, rho: f64) -> u8 {
        let s0 = (alpha * rho + beta1) * (rho * (alpha - 1.0) + beta1);
        let s1 = (alpha * rho + beta1) * (rho * (alpha - 1.0) + beta1 - 1.0);
        if s0 == 0.0 || s1 == 0.0 {
            return 0;
        }
        match (s0 > 0.0, s1 > 0.0) {
            (true, true) => 1,
            (false, true) => 2,
            (true, false) => 3,
            (false, false) => 4,
        }
    }

    #[test]
    fn every_cell_matches_the_sign_pattern() {
        for beta1 in BETAS {
            let g = default_grid(beta1);
            assert_eq!(g.len(), NA * NR, "beta1 = {beta1}: grid size");
            for &(alpha, rho, t) in &g {
                assert!(
                    alpha > beta1 && alpha < 2.0,
                    "alpha = {alpha} inside (beta1, 2)"
                );
                assert!((-4.0..=4.0).contains(&rho), "rho = {rho} inside [-4, 4]");
                assert_eq!(
                    t.code(),
                    expected_code(alpha, beta1, rho),
                    "beta1 = {beta1}, alpha = {alpha}, rho = {rho}"
                );
            }
        }
    }

    #[test]
    fn grid_points_come_from_the_index() {
        let g = ChartGrid::new(0.75, (0.75, 2.0), (-4.0, 4.0), 5, 3).expect("valid grid");
        let alphas: Vec<f64> = (0..5).map(|i| g.alpha(i)).collect();
        assert_eq!(alphas, [0.875, 1.125, 1.375, 1.625, 1.875], "cell centres");
        assert_eq!(
            [g.rho(0), g.rho(1), g.rho(2)],
            [-16.0 / 6.0, 0.0, 16.0 / 6.0],
            "rho"
        );
        let narrow = ChartGrid::new(0.75, (0.75, 2.0), (-0.3, 0.3), 5, 7).expect("valid grid");
        assert_eq!(
            narrow.rho(3).to_bits(),
            0,
            "the middle of a symmetric range is +0"
        );
        assert_eq!(narrow.rho(0), -narrow.rho(6), "symmetric cells");
        let pts = g.points();
        assert_eq!(
            (pts[6].0, pts[6].1),
            (g.alpha(1), g.rho(1)),
            "rho-major order"
        );
    }

    #[test]
    fn section_8_facts_hold() {
        for beta1 in BETAS {
            let g = default_grid(beta1);
            let iv: Vec<_> = g.iter().filter(|p| p.2 == RegionType::IV).collect();
            assert_eq!(
                !iv.is_empty(),
                beta1 < 1.0,
                "beta1 = {beta1}: type IV exists iff beta1 < 1"
            );
            for &&(alpha, rho, _) in &iv {
                assert!(alpha < 1.0, "type IV at alpha = {alpha}");
                let above = rho > beta1 / (1.0 - alpha);
                let below = rho < (-beta1 / alpha).min(-(1.0 - beta1) / (1.0 - alpha));
                assert!(
                    above || below,
                    "type IV at ({alpha}, {rho}) outside its two patches"
                );
            }
            // Eq. 7: the rho = 0 row.
            let row: Vec<_> = g.iter().filter(|p| p.1 == 0.0).collect();
            assert_eq!(row.len(), NA, "beta1 = {beta1}: the rho = 0 row is sampled");
            let want = if beta1 > 1.0 {
                RegionType::I
            } else if beta1 < 1.0 {
                RegionType::III
            } else {
                RegionType::Boundary
            };
            assert!(
                row.iter().all(|p| p.2 == want),
                "beta1 = {beta1}: rho = 0 is {want:?}"
            );
            if beta1 > 1.0 {
                for t in [RegionType::II, RegionType::III] {
                    let band: Vec<_> = g.iter().filter(|p| p.2 == t).collect();
                    assert!(!band.is_empty(), "{t:?} band exists");
                    assert!(
                        band.iter().all(|p| p.1 < 0.0),
                        "{t:?} only for counter-rotation"
                    );
                }
            }
        }
    }

    #[test]
    fn golden_cases_have_their_chart_type() {
        // (alpha, beta1, rho, chart_type) of G01-G11 in tests/data/dualspin_golden.json.
        let cases = [
            (0.9, 0.8, 0.0, 3),
            (0.9, 0.8, 0.0, 3),
            (0.9, 0.8, 0.0, 3),
            (1.2, 1.1, 0.0, 1),
            (1.2, 1.1, 0.0, 1),
            (1.5, 0.1, 0.1, 3),
            (1.5, 0.75, 0.0, 3),
            (1.6, 1.25, 0.0, 1),
            (1.5, 1.0, -0.3, 3),
            (1.5, 1.25, -1.5, 2),
            (0.9, 0.75, -3.0, 4),
        ];
        for (alpha, beta1, rho, code) in cases {
            assert_eq!(
                classify(alpha, beta1, rho).code(),
                code,
                "({alpha}, {beta1}, {rho})"
            );
        }
        assert_eq!(
            classify(f64::NAN, 1.0, 0.5),
            RegionType::Boundary,
            "NaN is undetermined"
        );
        // S_0 = 2.5e-200 * 1.5e-200 underflows to 0; the signs do not.
        assert_eq!(
            classify(1.5, 1e-200, 1e-200).code(),
            3,
            "no underflow to a boundary"
        );
    }

    /// The defining equation of each line, written out again.
    fn residual(line: BoundaryLine, beta1: f64, (alpha, rho): (f64, f64)) -> f64 {
        match line {
            BoundaryLine::AxialMomentum => alpha * rho + beta1,
            BoundaryLine::Lambda0 => rho * (alpha - 1.0) + beta1,
            BoundaryLine::Lambda1 => rho * (alpha - 1.0) + beta1 - 1.0,
        }
    }

    #[test]
    fn boundary_curves_satisfy_their_equations() {
        for beta1 in BETAS {
            let curves = boundary_curves(beta1, default_alpha_range(beta1), DEFAULT_RHO_RANGE)
                .expect("valid domain");
            for c in &curves {
                assert!(c.points.len() >= 2, "{:?}: a polyline", c.line);
                for &p in &c.points {
                    let r = residual(c.line, beta1, p);
                    assert!(
                        r.abs() <= 1e-12,
                        "beta1 = {beta1}, {:?} at {p:?}: residual {r}",
                        c.line
                    );
                    assert!(p.0 >= beta1 && p.0 <= 2.0, "{p:?} in alpha range");
                    assert!(p.1 >= -4.0 && p.1 <= 4.0, "{p:?} in rho range");
                }
                assert!(
                    c.points.windows(2).all(|w| w[0].0 < w[1].0),
                    "{:?}: sampled along increasing alpha",
                    c.line
                );
            }
            let pieces = |l: BoundaryLine| curves.iter().filter(|c| c.line == l).count();
            let split = if beta1 < 1.0 { 2 } else { 1 };
            assert_eq!(pieces(BoundaryLine::AxialMomentum), 1, "beta1 = {beta1}");
            assert_eq!(
                pieces(BoundaryLine::Lambda0),
                split,
                "beta1 = {beta1}: lambda0 pieces"
            );
            assert_eq!(
                pieces(BoundaryLine::Lambda1),
                split,
                "beta1 = {beta1}: lambda1 pieces"
            );
        }
        // Design §8: the axial curve runs from (beta1, -1) to (2, -beta1/2).
        let curves = boundary_curves(0.75, (0.75, 2.0), (-4.0, 4.0)).expect("valid domain");
        let axial = &curves[0].points;
        assert_eq!(axial[0], (0.75, -1.0), "start");
        assert_eq!(axial[axial.len() - 1], (2.0, -0.375), "end");
        // For beta1 = 1, lambda_1 = 0 is the line rho = 0, plus alpha = 1 when that is inside.
        let flat = boundary_curves(1.0, (0.5, 2.0), (-4.0, 4.0)).expect("valid domain");
        let l1: Vec<_> = flat
            .iter()
            .filter(|c| c.line == BoundaryLine::Lambda1)
            .collect();
        assert_eq!(l1.len(), 2, "horizontal and vertical pieces");
        assert!(l1[0].points.iter().all(|p| p.1 == 0.0), "rho = 0");
        assert_eq!(l1[1].points, [(1.0, -4.0), (1.0, 4.0)], "alpha = 1");
    }

    fn inside_polygon(poly: &[(f64, f64)], (x, y): (f64, f64)) -> bool {
        let mut inside = false;
        let mut j = poly.len() - 1;
        for i in 0..poly.len() {
            let ((xi, yi), (xj, yj)) = (poly[i], poly[j]);
            if (yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi {
                inside = !inside;
            }
            j = i;
        }
        inside
    }

    #[test]
    fn region_polygons_tile_the_chart_by_type() {
        for beta1 in BETAS {
            let d = Domain::new(beta1, default_alpha_range(beta1), DEFAULT_RHO_RANGE)
                .expect("valid domain");
            let regions = d.regions();
            let area: f64 = regions
                .iter()
                .map(|(_, p)| {
                    let n = p.len();
                    0.5 * (0..n)
                        .map(|k| p[k].0 * p[(k + 1) % n].1 - p[(k + 1) % n].0 * p[k].1)
                        .sum::<f64>()
                        .abs()
                })
                .sum();
            let full = (2.0 - beta1) * 8.0;
            assert!(
                (area - full).abs() < 1e-9 * full,
                "beta1 = {beta1}: areas {area} vs {full}"
            );
            let g = ChartGrid::new(beta1, default_alpha_range(beta1), DEFAULT_RHO_RANGE, 37, 53)
                .expect("valid grid");
            for (alpha, rho, t) in g.points() {
                if t == RegionType::Boundary {
                    // On a polygon edge, where the even-odd test is ambiguous.
                    continue;
                }
                let hits: Vec<RegionType> = regions
                    .iter()
                    .filter(|(_, p)| inside_polygon(p, (alpha, rho)))
                    .map(|(u, _)| *u)
                    .collect();
                assert_eq!(
                    hits,
                    [t],
                    "beta1 = {beta1}: ({alpha}, {rho}) in one polygon of its type"
                );
            }
        }
    }

    #[test]
    fn bad_inputs_name_the_field() {
        let err = |b, a, r, na, nr| {
            ChartGrid::new(b, a, r, na, nr)
                .expect_err("invalid input")
                .to_string()
        };
        let ok = ((0.75, 2.0), (-4.0, 4.0));
        for b in [0.0, 2.0, -1.0, f64::NAN] {
            assert!(
                err(b, ok.0, ok.1, 10, 10).starts_with(&format!("beta1 = {b}: ")),
                "{b}"
            );
        }
        assert_eq!(
            err(1.0, (2.0, 1.0), ok.1, 10, 10),
            "alpha_range = (2, 1): must be finite with lo < hi",
            "reversed"
        );
        assert!(
            err(1.0, ok.0, (-f64::INFINITY, 4.0), 10, 10).starts_with("rho_range = (-inf, 4)"),
            "inf"
        );
        assert_eq!(
            err(1.0, ok.0, ok.1, 1, 10),
            "n_alpha = 1: must be in 2..=2000",
            "too few"
        );
        assert_eq!(
            err(1.0, ok.0, ok.1, 10, 2001),
            "n_rho = 2001: must be in 2..=2000",
            "too many"
        );
        assert!(
            ChartGrid::new(1.0, ok.0, ok.1, 2, 2000).is_ok(),
            "limits are allowed"
        );
        assert!(
            boundary_curves(2.5, ok.0, ok.1).is_err(),
            "curves validate too"
        );
    }
}
