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
//! Pure computation: the SVG and CSV come back as strings.

use std::fmt;

use crate::report::svg::{
    Anchor, Axis, Color, Dash, LegendPlace, Plot, PlotError, Stroke, Swatch, TextStyle,
};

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

    /// The paper's Roman numeral, or "boundary".
    pub const fn label(self) -> &'static str {
        match self {
            RegionType::Boundary => "boundary",
            RegionType::I => "I",
            RegionType::II => "II",
            RegionType::III => "III",
            RegionType::IV => "IV",
        }
    }

    /// Legend text.
    pub const fn description(self) -> &'static str {
        match self {
            RegionType::Boundary => "boundary: S₀ = 0 or S₁ = 0",
            RegionType::I => "I: stable, r = 0 and r = 1",
            RegionType::II => "II: stable for r = 1 (rotor) only",
            RegionType::III => "III: stable for r = 0 (platform) only",
            RegionType::IV => "IV: unstable, r = 0 and r = 1",
        }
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

/// The region type of Eq. (6) at (alpha, beta1, rho), in f64. Inputs are not validated; a NaN
/// gives [`RegionType::Boundary`].
pub fn classify(alpha: f64, beta1: f64, rho: f64) -> RegionType {
    let lambda = |r: f64| rho * (alpha - 1.0) + beta1 - r;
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
    /// The plot rejected an axis.
    Plot(PlotError),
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
            ChartError::Plot(e) => write!(f, "chart plot: {e}"),
        }
    }
}

impl std::error::Error for ChartError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ChartError::Plot(e) => Some(e),
            _ => None,
        }
    }
}

impl From<PlotError> for ChartError {
    fn from(e: PlotError) -> Self {
        ChartError::Plot(e)
    }
}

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

    /// Legend text.
    pub const fn name(self) -> &'static str {
        match self {
            BoundaryLine::AxialMomentum => "α ρ + β₁ = 0",
            BoundaryLine::Lambda0 => "λ₀ = 0 (r = 0)",
            BoundaryLine::Lambda1 => "λ₁ = 0 (r = 1)",
        }
    }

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

    fn stroke(self) -> Stroke {
        let (color, dash) = match self {
            BoundaryLine::AxialMomentum => (Color::BLACK, Dash::Solid),
            BoundaryLine::Lambda0 => (Color::rgb(0x1f, 0x4e, 0x9c), Dash::Dashed),
            BoundaryLine::Lambda1 => (Color::rgb(0xb2, 0x18, 0x2b), Dash::DashDot),
        };
        Stroke {
            color,
            width: 2.0,
            dash,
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

fn region_color(t: RegionType) -> Color {
    match t {
        RegionType::Boundary => Color::WHITE,
        RegionType::I => Color::rgb(0xb8, 0xe1, 0x86),
        RegionType::II => Color::rgb(0x92, 0xc5, 0xde),
        RegionType::III => Color::rgb(0xfd, 0xd4, 0x9e),
        RegionType::IV => Color::rgb(0xf4, 0xa5, 0x82),
    }
}

/// A patch that is not the largest of its type gets a label only with this much room, px.
const MIN_LABEL_ROOM_PX: f64 = 8.0;
/// Label font size, px: the room around the label's centre times this, within the limits below.
const LABEL_SIZE_PER_ROOM: f64 = 1.15;
const LABEL_SIZE: (f64, f64) = (10.0, 16.0);
/// Room (px) given up per px of distance from a patch's centroid when choosing the label's
/// cell, so that a flat ridge of equal room puts the label in its middle.
const CENTRE_PULL: f64 = 0.02;

/// A Roman numeral to write on the chart.
struct LabelSite {
    alpha: f64,
    rho: f64,
    region: RegionType,
    /// Distance from the site to the patch's rim, px.
    room: f64,
}

/// Where to write the Roman numerals. For each connected patch of one type on the grid, the
/// site is the cell with the most room (chamfer distance in px to a cell of another type or to
/// the chart's edge), pulled slightly towards the patch's centroid. Every patch with room for
/// a label gets one, and the largest patch of each type always does.
fn label_sites(grid: &ChartGrid, (wx, wy): (f64, f64)) -> Vec<LabelSite> {
    let (na, nr) = (grid.n_alpha, grid.n_rho);
    let types: Vec<RegionType> = grid.points().into_iter().map(|(_, _, t)| t).collect();
    let neighbours = |i: usize, j: usize| {
        [
            (i.wrapping_sub(1), j),
            (i + 1, j),
            (i, j.wrapping_sub(1)),
            (i, j + 1),
        ]
        .into_iter()
        .filter(|&(x, y)| x < na && y < nr)
    };
    // Distance transform seeded at cells on a patch's rim, in two chamfer passes.
    let mut dist: Vec<f64> = (0..na * nr)
        .map(|k| {
            let (i, j) = (k % na, k / na);
            let rim = i == 0
                || j == 0
                || i == na - 1
                || j == nr - 1
                || neighbours(i, j).any(|(x, y)| types[y * na + x] != types[k]);
            if rim { 0.0 } else { f64::INFINITY }
        })
        .collect();
    let wd = wx.hypot(wy);
    let forward = [(-1, 0, wx), (0, -1, wy), (-1, -1, wd), (1, -1, wd)];
    let backward = forward.map(|(di, dj, w)| (-di, -dj, w));
    let relax = |dist: &mut Vec<f64>, i: usize, j: usize, steps: &[(isize, isize, f64)]| {
        for &(di, dj, w) in steps {
            let (x, y) = (i.wrapping_add_signed(di), j.wrapping_add_signed(dj));
            if x < na && y < nr {
                let cand = dist[y * na + x] + w;
                if cand < dist[j * na + i] {
                    dist[j * na + i] = cand;
                }
            }
        }
    };
    for j in 0..nr {
        for i in 0..na {
            relax(&mut dist, i, j, &forward);
        }
    }
    for j in (0..nr).rev() {
        for i in (0..na).rev() {
            relax(&mut dist, i, j, &backward);
        }
    }
    // Connected patches (4-neighbours) as (type, size, site cell).
    let mut seen = vec![false; na * nr];
    let mut patches: Vec<(RegionType, usize, usize)> = Vec::new();
    for start in 0..na * nr {
        if seen[start] || types[start] == RegionType::Boundary {
            continue;
        }
        let t = types[start];
        let mut cells = vec![start];
        seen[start] = true;
        let mut next = 0;
        while next < cells.len() {
            let k = cells[next];
            next += 1;
            for (x, y) in neighbours(k % na, k / na) {
                let n = y * na + x;
                if !seen[n] && types[n] == t {
                    seen[n] = true;
                    cells.push(n);
                }
            }
        }
        let px = |k: usize| ((k % na) as f64 * wx, (k / na) as f64 * wy);
        let count = cells.len() as f64;
        let (cx, cy) = cells.iter().fold((0.0, 0.0), |(sx, sy), &k| {
            let (x, y) = px(k);
            (sx + x / count, sy + y / count)
        });
        let score = |k: usize| {
            let (x, y) = px(k);
            dist[k] - CENTRE_PULL * (x - cx).hypot(y - cy)
        };
        // Cells are visited in a fixed order, and ties keep the lowest index.
        let site = cells.iter().copied().fold(start, |best, k| {
            let (sk, sb) = (score(k), score(best));
            if sk > sb || (sk == sb && k < best) {
                k
            } else {
                best
            }
        });
        patches.push((t, cells.len(), site));
    }
    let largest = |t: RegionType| {
        patches
            .iter()
            .enumerate()
            .filter(|(_, p)| p.0 == t)
            .max_by(|(ka, a), (kb, b)| a.1.cmp(&b.1).then(kb.cmp(ka)))
            .map(|(k, _)| k)
    };
    patches
        .iter()
        .enumerate()
        .filter(|&(k, &(t, _, site))| dist[site] >= MIN_LABEL_ROOM_PX || largest(t) == Some(k))
        .map(|(_, &(region, _, site))| LabelSite {
            alpha: grid.alpha(site % na),
            rho: grid.rho(site / na),
            region,
            room: dist[site],
        })
        .collect()
}

/// beta1 for a title: "1.0" rather than "1".
fn fmt_beta1(beta1: f64) -> String {
    if beta1.fract() == 0.0 {
        format!("{beta1:.1}")
    } else {
        format!("{beta1}")
    }
}

/// The stability chart as an SVG document: regions as exact polygons coloured by type, the
/// boundary lines on top, a Roman numeral in each region, axes and a legend. The `n_alpha` by
/// `n_rho` grid only places the labels.
///
/// # Errors
/// As [`ChartGrid::new`].
pub fn chart_svg(
    beta1: f64,
    alpha_range: (f64, f64),
    rho_range: (f64, f64),
    n_alpha: usize,
    n_rho: usize,
) -> Result<String, ChartError> {
    let grid = ChartGrid::new(beta1, alpha_range, rho_range, n_alpha, n_rho)?;
    let domain = grid.domain;
    let title = format!(
        "Stability chart, β₁ = {} (Eq. 6, r = 0 and r = 1)",
        fmt_beta1(beta1)
    );
    let x = Axis::linear("α = I/J", domain.alpha.0, domain.alpha.1)?;
    let y = Axis::linear("ρ = s/Ω", domain.rho.0, domain.rho.1)?;
    let mut plot = Plot::new(&title, x, y);
    plot.set_legend_place(LegendPlace::Outside);
    plot.set_grid_above(true);

    let regions = domain.regions();
    let curves = domain.curves();
    for t in RegionType::REGIONS {
        if regions.iter().any(|(u, _)| *u == t) {
            plot.legend_entry(t.description(), Swatch::Fill(region_color(t)));
        }
    }
    for line in BoundaryLine::ALL {
        if curves.iter().any(|c| c.line == line) {
            plot.legend_entry(line.name(), Swatch::Line(line.stroke()));
        }
    }
    for (t, poly) in &regions {
        plot.polygon(poly, region_color(*t), 1.0);
    }
    for c in &curves {
        plot.polyline(&c.points, c.line.stroke());
    }
    let (w, h) = plot.plot_size();
    let cell_px = (w / n_alpha as f64, h / n_rho as f64);
    for site in label_sites(&grid, cell_px) {
        let style = TextStyle {
            size: (LABEL_SIZE_PER_ROOM * site.room).clamp(LABEL_SIZE.0, LABEL_SIZE.1),
            anchor: Anchor::Middle,
            bold: true,
            halo: true,
            ..TextStyle::default()
        };
        plot.text(site.alpha, site.rho, site.region.label(), style);
    }
    Ok(plot.render())
}

/// The grid as CSV with header `alpha,rho,type` (type as its integer code 0-4); floats in Rust's
/// shortest round-trip form, so the text reproduces the f64 values exactly.
pub fn chart_csv(grid: &[(f64, f64, RegionType)]) -> String {
    let mut s = String::with_capacity(16 + grid.len() * 32);
    s.push_str("alpha,rho,type\n");
    for (alpha, rho, t) in grid {
        s.push_str(&format!("{alpha},{rho},{}\n", t.code()));
    }
    s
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
    fn svg_labels_the_regions_that_exist() {
        for beta1 in BETAS {
            let svg = chart_svg(
                beta1,
                default_alpha_range(beta1),
                DEFAULT_RHO_RANGE,
                300,
                301,
            )
            .expect("valid chart");
            let g = default_grid(beta1);
            for t in RegionType::REGIONS {
                let exists = g.iter().any(|p| p.2 == t);
                let label = format!(">{}</text>", t.label());
                assert_eq!(svg.contains(&label), exists, "beta1 = {beta1}: label {t:?}");
                assert_eq!(
                    svg.contains(t.description()),
                    exists,
                    "beta1 = {beta1}: legend {t:?}"
                );
            }
            let title = format!("Stability chart, β₁ = {}", fmt_beta1(beta1));
            assert!(svg.contains(&title), "beta1 = {beta1}: title");
            assert!(
                svg.contains("α = I/J") && svg.contains("ρ = s/Ω"),
                "axis labels"
            );
            assert_eq!(
                svg.matches("<text").count(),
                svg.matches("</text>").count(),
                "texts closed"
            );
            let again = chart_svg(
                beta1,
                default_alpha_range(beta1),
                DEFAULT_RHO_RANGE,
                300,
                301,
            )
            .expect("valid chart");
            assert_eq!(svg, again, "deterministic");
        }
        assert!(
            chart_svg(1.0, (1.0, 2.0), (-4.0, 4.0), 50, 51)
                .expect("valid chart")
                .contains("Stability chart, β₁ = 1.0 (Eq. 6, r = 0 and r = 1)"),
            "title format"
        );
    }

    #[test]
    fn label_sites_lie_in_their_regions() {
        for beta1 in BETAS {
            let g = ChartGrid::new(
                beta1,
                default_alpha_range(beta1),
                DEFAULT_RHO_RANGE,
                200,
                201,
            )
            .expect("valid grid");
            let sites = label_sites(&g, (3.0, 2.5));
            for s in &sites {
                assert_eq!(
                    classify(s.alpha, beta1, s.rho),
                    s.region,
                    "site ({}, {})",
                    s.alpha,
                    s.rho
                );
                assert!(s.room > 0.0, "a site is off the rim");
            }
            let mut types: Vec<RegionType> = sites.iter().map(|s| s.region).collect();
            types.sort();
            types.dedup();
            let mut present: Vec<RegionType> = g.points().iter().map(|p| p.2).collect();
            present.retain(|t| *t != RegionType::Boundary);
            present.sort();
            present.dedup();
            assert_eq!(types, present, "beta1 = {beta1}: every type labelled");
        }
    }

    #[test]
    fn csv_round_trips() {
        let g = grid(0.75, (0.75, 2.0), (-4.0, 4.0), 3, 2).expect("valid grid");
        let csv = chart_csv(&g);
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("alpha,rho,type"), "header");
        assert_eq!(lines.next(), Some("0.9583333333333334,-2,2"), "first row");
        let rows: Vec<(f64, f64, u8)> = csv
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (
                    f[0].parse().expect("alpha"),
                    f[1].parse().expect("rho"),
                    f[2].parse().expect("type"),
                )
            })
            .collect();
        let want: Vec<(f64, f64, u8)> = g.iter().map(|p| (p.0, p.1, p.2.code())).collect();
        assert_eq!(rows, want, "exact round trip");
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
        assert!(
            chart_svg(1.0, ok.0, (1.0, 1.0), 10, 10).is_err(),
            "svg validates too"
        );
    }
}
