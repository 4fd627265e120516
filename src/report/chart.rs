//! The stability chart of `model::dualspin::charts` (the paper's Figs. 2-4) as SVG and CSV:
//! region polygons coloured by type, the boundary lines, a Roman numeral placed in each patch,
//! and the classified grid as a table.

use crate::model::dualspin::charts::{BoundaryLine, ChartGrid, RegionType};
use crate::report::svg::{
    Anchor, Axis, Color, Dash, LegendPlace, Plot, PlotError, Stroke, Swatch, TextStyle,
};

fn region_color(t: RegionType) -> Color {
    match t {
        RegionType::Boundary => Color::WHITE,
        RegionType::I => Color::rgb(0xb8, 0xe1, 0x86),
        RegionType::II => Color::rgb(0x92, 0xc5, 0xde),
        RegionType::III => Color::rgb(0xfd, 0xd4, 0x9e),
        RegionType::IV => Color::rgb(0xf4, 0xa5, 0x82),
    }
}

/// The paper's Roman numeral of a region, or "boundary".
const fn region_label(t: RegionType) -> &'static str {
    match t {
        RegionType::Boundary => "boundary",
        RegionType::I => "I",
        RegionType::II => "II",
        RegionType::III => "III",
        RegionType::IV => "IV",
    }
}

/// Legend text of a region type.
const fn region_description(t: RegionType) -> &'static str {
    match t {
        RegionType::Boundary => "boundary: S₀ = 0 or S₁ = 0",
        RegionType::I => "I: stable, r = 0 and r = 1",
        RegionType::II => "II: stable for r = 1 (rotor) only",
        RegionType::III => "III: stable for r = 0 (platform) only",
        RegionType::IV => "IV: unstable, r = 0 and r = 1",
    }
}

/// Legend text of a boundary line.
const fn line_name(line: BoundaryLine) -> &'static str {
    match line {
        BoundaryLine::AxialMomentum => "α ρ + β₁ = 0",
        BoundaryLine::Lambda0 => "λ₀ = 0 (r = 0)",
        BoundaryLine::Lambda1 => "λ₁ = 0 (r = 1)",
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
    let (na, nr) = (grid.n_alpha(), grid.n_rho());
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
/// [`PlotError`] if an axis rejects the grid's ranges (which [`ChartGrid::new`] has already
/// checked the same way).
pub fn chart_svg(grid: &ChartGrid) -> Result<String, PlotError> {
    Ok(chart_plot(grid)?.render())
}

/// The stability chart as a plot, for more layers on top (the report's sample cloud).
///
/// # Errors
/// As [`chart_svg`].
pub fn chart_plot(grid: &ChartGrid) -> Result<Plot, PlotError> {
    let (alpha, rho) = (grid.alpha_range(), grid.rho_range());
    let title = format!(
        "Stability chart, β₁ = {} (Eq. 6, r = 0 and r = 1)",
        fmt_beta1(grid.beta1())
    );
    let x = Axis::linear("α = I/J", alpha.0, alpha.1)?;
    let y = Axis::linear("ρ = s/Ω", rho.0, rho.1)?;
    let mut plot = Plot::new(&title, x, y);
    plot.set_legend_place(LegendPlace::Outside);
    plot.set_grid_above(true);

    let regions = grid.regions();
    let curves = grid.curves();
    for t in RegionType::REGIONS {
        if regions.iter().any(|(u, _)| *u == t) {
            plot.legend_entry(region_description(t), Swatch::Fill(region_color(t)));
        }
    }
    for line in BoundaryLine::ALL {
        if curves.iter().any(|c| c.line == line) {
            plot.legend_entry(line_name(line), Swatch::Line(line_stroke(line)));
        }
    }
    for (t, poly) in &regions {
        plot.polygon(poly, region_color(*t), 1.0);
    }
    for c in &curves {
        plot.polyline(&c.points, line_stroke(c.line));
    }
    let (w, h) = plot.plot_size();
    let cell_px = (w / grid.n_alpha() as f64, h / grid.n_rho() as f64);
    for site in label_sites(grid, cell_px) {
        let style = TextStyle {
            size: (LABEL_SIZE_PER_ROOM * site.room).clamp(LABEL_SIZE.0, LABEL_SIZE.1),
            anchor: Anchor::Middle,
            bold: true,
            halo: true,
            ..TextStyle::default()
        };
        plot.text(site.alpha, site.rho, region_label(site.region), style);
    }
    Ok(plot)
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

fn line_stroke(line: BoundaryLine) -> Stroke {
    let (color, dash) = match line {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dualspin::charts::{DEFAULT_RHO_RANGE, classify, default_alpha_range, grid};

    const BETAS: [f64; 3] = [0.75, 1.0, 1.25];

    fn default_grid(beta1: f64) -> Vec<(f64, f64, RegionType)> {
        grid(
            beta1,
            default_alpha_range(beta1),
            DEFAULT_RHO_RANGE,
            250,
            401,
        )
        .expect("valid grid")
    }

    fn default_svg(beta1: f64) -> String {
        let g = ChartGrid::new(
            beta1,
            default_alpha_range(beta1),
            DEFAULT_RHO_RANGE,
            300,
            301,
        )
        .expect("valid grid");
        chart_svg(&g).expect("valid chart")
    }

    #[test]
    fn svg_labels_the_regions_that_exist() {
        for beta1 in BETAS {
            let svg = default_svg(beta1);
            let g = default_grid(beta1);
            for t in RegionType::REGIONS {
                let exists = g.iter().any(|p| p.2 == t);
                let label = format!(">{}</text>", region_label(t));
                assert_eq!(svg.contains(&label), exists, "beta1 = {beta1}: label {t:?}");
                assert_eq!(
                    svg.contains(region_description(t)),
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
            let again = default_svg(beta1);
            assert_eq!(svg, again, "deterministic");
        }
        assert!(
            chart_svg(&ChartGrid::new(1.0, (1.0, 2.0), (-4.0, 4.0), 50, 51).expect("valid grid"))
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
}
