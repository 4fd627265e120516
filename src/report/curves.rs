//! The showcase curves of `model::penetration::curves` as text: a CSV table of every
//! variant and fit, and one SVG chart per alloy. Units: V in m/s in the CSV, km/s on the chart.

use crate::model::penetration::curves::{
    Alloy, CurvePoint, SHOWCASE_DIAMETER, VARIANTS, curve_points, table_speeds,
};
use crate::report::svg::{
    Anchor, Axis, Color, Dash, LegendPlace, Marker, Plot, Stroke, Swatch, TextStyle,
};
use std::fmt::Write as _;

/// The CSV header of [`curves_csv`].
pub fn csv_header() -> String {
    let mut h = String::from("target,V_m_s,u_p_m_s,eps_l,rho_l_kg_m3,B1,B2,p_s_Pa");
    for var in &VARIANTS {
        let _ = write!(h, ",qt_over_D_{}", var.key);
    }
    h.push_str(",compressible_over_incompressible");
    h.push_str(",P_over_d_cour_palais_EMPIRICAL,P_over_d_charters_summers_EMPIRICAL");
    h
}

/// Both alloys at `speeds` (m/s) as CSV: one row per alloy and speed, numbers in Rust's
/// shortest round-trip form, NaN where the model refuses the input. The `_EMPIRICAL` columns are
/// the fits of `tests/data/penetration_cases.md` §1, not this model.
pub fn curves_csv(speeds: &[f64]) -> String {
    let mut s = csv_header();
    s.push('\n');
    for alloy in Alloy::ALL {
        for p in curve_points(alloy, speeds) {
            let _ = write!(
                s,
                "{},{},{},{},{},{},{},{}",
                alloy.name(),
                p.v,
                p.u_p,
                p.eps_l,
                p.rho_l,
                p.b1,
                p.b2,
                p.p_s
            );
            for q in p.q_over_d {
                let _ = write!(s, ",{q}");
            }
            let _ = writeln!(
                s,
                ",{},{},{}",
                p.q_over_d[0] / p.q_over_d[1],
                p.cour_palais,
                p.charters_summers
            );
        }
    }
    s
}

/// Line styles of the variants (same order as [`VARIANTS`]) and of the two fits.
fn variant_stroke(k: usize) -> Stroke {
    let blue = Color::rgb(0x1f, 0x4e, 0x9a);
    let (color, width, dash) = match k {
        0 => (blue, 2.8, Dash::Solid),
        1 => (Color::rgb(0xc0, 0x39, 0x2b), 2.8, Dash::Solid),
        2 => (Color::rgb(0x2e, 0x86, 0xc1), 1.8, Dash::Dashed),
        3 => (Color::rgb(0x7d, 0x3c, 0x98), 1.8, Dash::DashDot),
        4 => (Color::rgb(0x17, 0x8a, 0x6e), 1.8, Dash::Dotted),
        _ => (Color::rgb(0xd6, 0x8a, 0x10), 1.8, Dash::Dotted),
    };
    Stroke { color, width, dash }
}

/// A quantity of a [`CurvePoint`].
type Field = fn(&CurvePoint) -> f64;

const EMPIRICAL: Color = Color::rgb(0x55, 0x55, 0x55);

/// The chart of `alloy` at `speeds` (m/s, at least two distinct positive values for a usable
/// chart; `curves::plot_speeds` is a good choice): `q_t/D` of every variant against V in km/s, the
/// two empirical fits in grey and labelled EMPIRICAL, markers at the §1 table speeds on the
/// default curve. Speeds that are not finite and positive are skipped.
pub fn curves_svg(alloy: Alloy, speeds: &[f64]) -> String {
    let speeds: Vec<f64> = speeds
        .iter()
        .copied()
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    let pts = curve_points(alloy, &speeds);
    let km = |v: f64| v / 1000.0;
    let v_max = speeds.iter().copied().fold(0.0f64, f64::max);
    let x_hi = if v_max > 0.0 {
        (km(v_max) - 1e-9).ceil()
    } else {
        10.0
    };
    let y_top = pts
        .iter()
        .flat_map(|p| {
            p.q_over_d
                .iter()
                .chain([&p.cour_palais, &p.charters_summers])
        })
        .copied()
        .filter(|q| q.is_finite())
        .fold(0.0f64, f64::max);
    let y_hi = if y_top > 0.0 {
        (1.04 * y_top / 2.0).ceil() * 2.0
    } else {
        1.0
    };
    let (Ok(x), Ok(y)) = (
        Axis::linear("impact speed V (km/s)", 0.0, x_hi),
        Axis::linear("terminal depth over diameter q_t/D (-)", 0.0, y_hi),
    ) else {
        return String::new();
    };
    let title = format!(
        "Steel sphere (D = {} mm) into {}: penetration depth vs impact speed",
        SHOWCASE_DIAMETER * 1000.0,
        alloy.name()
    );
    let mut plot = Plot::new(&title, x, y);
    plot.set_legend_place(LegendPlace::TopLeft);

    // Empirical fits first, so the model curves are drawn over them.
    let fits: [(&str, Field, Dash); 2] = [
        (
            "Cour-Palais fit (EMPIRICAL)",
            |p| p.cour_palais,
            Dash::Dashed,
        ),
        (
            "Charters-Summers fit (EMPIRICAL)",
            |p| p.charters_summers,
            Dash::DashDot,
        ),
    ];
    for (label, f, dash) in fits {
        let line: Vec<(f64, f64)> = pts.iter().map(|p| (km(p.v), f(p))).collect();
        let stroke = Stroke {
            color: EMPIRICAL,
            width: 1.6,
            dash,
        };
        plot.polyline(&line, stroke);
        if let Some(&(xe, ye)) = line.iter().rev().find(|(_, y)| y.is_finite()) {
            let label_style = TextStyle {
                size: 11.0,
                color: EMPIRICAL,
                anchor: Anchor::End,
                bold: false,
                halo: true,
            };
            // Charters-Summers is labelled above its line, Cour-Palais below (the
            // incompressible curve runs just above it).
            let (short, dy) = if label.contains("Cour") {
                ("Cour-Palais (empirical)", -0.045 * y_hi)
            } else {
                ("Charters-Summers (empirical)", 0.03 * y_hi)
            };
            plot.text(xe - 0.1, ye + dy, short, label_style);
        }
        plot.legend_entry(label, Swatch::Line(stroke));
    }
    for k in (0..VARIANTS.len()).rev() {
        let line: Vec<(f64, f64)> = pts.iter().map(|p| (km(p.v), p.q_over_d[k])).collect();
        plot.polyline(&line, variant_stroke(k));
    }
    for (k, var) in VARIANTS.iter().enumerate() {
        plot.legend_entry(var.label, Swatch::Line(variant_stroke(k)));
    }
    let note = TextStyle {
        size: 11.0,
        color: EMPIRICAL,
        anchor: Anchor::End,
        bold: false,
        halo: true,
    };
    plot.text(
        0.99 * x_hi,
        0.07 * y_hi,
        "default: impedance-match lock, projected force, added mass; markers: table points",
        note,
    );
    plot.text(
        0.99 * x_hi,
        0.03 * y_hi,
        "rigid-sphere model (upper-bound-like at hypervelocity); fits: semi-infinite Al",
        note,
    );
    // Section-1 table speeds on the default and incompressible curves.
    let table = curve_points(alloy, &table_speeds());
    for (k, marker) in [(0usize, Marker::Circle), (1, Marker::Square)] {
        let m: Vec<(f64, f64)> = table
            .iter()
            .filter(|p| p.v <= v_max)
            .map(|p| (km(p.v), p.q_over_d[k]))
            .collect();
        plot.markers(&m, marker, variant_stroke(k).color, 6.0);
    }
    plot.render()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::penetration::curves::plot_speeds;

    /// `tests/data/penetration_cases.md` §1, both tables verbatim (V km/s, u_p km/s, eps_l, rho_l, B1, B2,
    /// p_s GPa, q_t/D compr., incompr., ratio, no AM, cosine, lock=rigid, Cour-Palais,
    /// Charters-Summers).
    const TABLE_2024: &str = "\
| 0.5 | 0.350 | 0.0604 | 2964 | 0.6468 | 1.1663 | 1.2087 | 0.641 | 0.491 | 1.306 | 0.581 | 0.667 | 0.668 | 0.529 | 0.964 |
| 1 | 0.694 | 0.1109 | 3132 | 0.5844 | 1.1168 | 1.0501 | 1.495 | 1.059 | 1.412 | 1.325 | 1.810 | 1.561 | 0.839 | 1.531 |
| 2 | 1.369 | 0.1912 | 3443 | 0.5241 | 1.0742 | 0.8938 | 2.815 | 1.942 | 1.450 | 2.499 | 4.005 | 2.922 | 1.332 | 2.430 |
| 3 | 2.034 | 0.2527 | 3727 | 0.4922 | 1.0543 | 0.8050 | 3.707 | 2.537 | 1.461 | 3.305 | 5.636 | 3.831 | 1.746 | 3.184 |
| 4 | 2.692 | 0.3014 | 3987 | 0.4717 | 1.0428 | 0.7441 | 4.368 | 2.976 | 1.467 | 3.906 | 6.879 | 4.499 | 2.115 | 3.858 |
| 5 | 3.346 | 0.3412 | 4228 | 0.4572 | 1.0352 | 0.6985 | 4.889 | 3.322 | 1.472 | 4.383 | 7.873 | 5.024 | 2.454 | 4.476 |
| 6 | 3.997 | 0.3744 | 4452 | 0.4464 | 1.0300 | 0.6626 | 5.319 | 3.607 | 1.475 | 4.778 | 8.697 | 5.455 | 2.771 | 5.055 |
| 7 | 4.645 | 0.4024 | 4660 | 0.4380 | 1.0261 | 0.6334 | 5.683 | 3.849 | 1.477 | 5.114 | 9.400 | 5.820 | 3.071 | 5.602 |
| 8 | 5.292 | 0.4265 | 4856 | 0.4312 | 1.0231 | 0.6090 | 6.000 | 4.059 | 1.478 | 5.406 | 10.012 | 6.135 | 3.357 | 6.123 |
| 10 | 6.583 | 0.4657 | 5212 | 0.4209 | 1.0189 | 0.5703 | 6.529 | 4.411 | 1.480 | 5.895 | 11.037 | 6.661 | 3.895 | 7.106 |";

    const TABLE_6061: &str = "\
| 0.5 | 0.352 | 0.0605 | 2877 | 0.6465 | 1.1661 | 0.7201 | 0.873 | 0.610 | 1.431 | 0.780 | 0.945 | 0.919 | 0.574 | 0.993 |
| 1 | 0.699 | 0.1111 | 3041 | 0.5841 | 1.1166 | 0.6015 | 1.948 | 1.284 | 1.517 | 1.723 | 2.510 | 2.045 | 0.912 | 1.577 |
| 2 | 1.378 | 0.1915 | 3343 | 0.5239 | 1.0741 | 0.4901 | 3.439 | 2.243 | 1.534 | 3.057 | 5.118 | 3.580 | 1.448 | 2.503 |
| 3 | 2.047 | 0.2530 | 3618 | 0.4920 | 1.0543 | 0.4300 | 4.407 | 2.866 | 1.538 | 3.936 | 6.927 | 4.564 | 1.897 | 3.280 |
| 4 | 2.710 | 0.3017 | 3871 | 0.4716 | 1.0427 | 0.3902 | 5.115 | 3.321 | 1.540 | 4.584 | 8.275 | 5.279 | 2.298 | 3.974 |
| 5 | 3.367 | 0.3414 | 4104 | 0.4572 | 1.0352 | 0.3613 | 5.670 | 3.677 | 1.542 | 5.096 | 9.342 | 5.837 | 2.666 | 4.611 |
| 6 | 4.022 | 0.3745 | 4321 | 0.4464 | 1.0299 | 0.3390 | 6.127 | 3.970 | 1.543 | 5.517 | 10.223 | 6.293 | 3.011 | 5.207 |
| 7 | 4.674 | 0.4025 | 4524 | 0.4379 | 1.0261 | 0.3212 | 6.513 | 4.219 | 1.544 | 5.875 | 10.971 | 6.678 | 3.337 | 5.771 |
| 8 | 5.325 | 0.4265 | 4713 | 0.4312 | 1.0231 | 0.3065 | 6.848 | 4.434 | 1.544 | 6.185 | 11.620 | 7.010 | 3.648 | 6.308 |
| 10 | 6.622 | 0.4656 | 5058 | 0.4209 | 1.0189 | 0.2837 | 7.406 | 4.795 | 1.545 | 6.703 | 12.704 | 7.563 | 4.233 | 7.320 |";

    /// CSV column of each table column, and the scale from CSV units to table units.
    const COLUMNS: [(&str, f64); 15] = [
        ("V_m_s", 1e-3),
        ("u_p_m_s", 1e-3),
        ("eps_l", 1.0),
        ("rho_l_kg_m3", 1.0),
        ("B1", 1.0),
        ("B2", 1.0),
        ("p_s_Pa", 1e-9),
        ("qt_over_D_compressible", 1.0),
        ("qt_over_D_incompressible", 1.0),
        ("compressible_over_incompressible", 1.0),
        ("qt_over_D_no_added_mass", 1.0),
        ("qt_over_D_cosine", 1.0),
        ("qt_over_D_lock_rigid", 1.0),
        ("P_over_d_cour_palais_EMPIRICAL", 1.0),
        ("P_over_d_charters_summers_EMPIRICAL", 1.0),
    ];

    /// The CSV at the table speeds reproduces every printed digit of both §1 tables.
    #[test]
    fn csv_reproduces_the_section_1_tables() {
        let csv = curves_csv(&table_speeds());
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().expect("header").split(',').collect();
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert_eq!(rows.len(), 2 * table_speeds().len(), "rows");
        for (alloy, table) in [("Al 2024-T3", TABLE_2024), ("Al 6061-T6", TABLE_6061)] {
            let ours: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0] == alloy).collect();
            for (line, row) in table.lines().zip(&ours) {
                let cells: Vec<&str> = line.trim_matches('|').split('|').map(str::trim).collect();
                assert_eq!(cells.len(), COLUMNS.len(), "table cells");
                for (cell, (name, scale)) in cells.iter().zip(COLUMNS) {
                    let col = header
                        .iter()
                        .position(|h| *h == name)
                        .unwrap_or_else(|| panic!("column {name}"));
                    let got: f64 = row[col].parse().expect("number");
                    let got = got * scale;
                    let want: f64 = cell.parse().expect("table number");
                    let decimals = cell.split('.').nth(1).map_or(0, str::len);
                    let half = 0.5 * 10f64.powi(-(decimals as i32));
                    assert!(
                        (got - want).abs() <= half * (1.0 + 1e-6),
                        "{alloy} V = {} {name}: {got} vs printed {cell}",
                        row[1]
                    );
                }
            }
        }
    }

    #[test]
    fn csv_has_one_row_per_alloy_and_speed_and_nan_for_refused_inputs() {
        let csv = curves_csv(&[-1.0, 1000.0]);
        let rows: Vec<&str> = csv.lines().collect();
        assert_eq!(rows.len(), 5, "header + 2 x 2 rows");
        assert!(rows[1].contains(",NaN,"), "V = -1 is refused: {}", rows[1]);
        let n = rows[0].split(',').count();
        assert!(
            rows.iter().all(|r| r.split(',').count() == n),
            "rectangular"
        );
    }

    #[test]
    fn svg_labels_the_empirical_fits_and_every_variant() {
        for alloy in Alloy::ALL {
            let svg = curves_svg(alloy, &plot_speeds());
            assert!(svg.starts_with("<?xml"), "an SVG document");
            assert!(svg.contains(alloy.name()), "title names the alloy");
            assert!(
                svg.contains("Cour-Palais fit (EMPIRICAL)"),
                "Cour-Palais labelled"
            );
            assert!(
                svg.contains("Charters-Summers fit (EMPIRICAL)"),
                "C-S labelled"
            );
            for var in &VARIANTS {
                assert!(svg.contains(var.label), "legend has {}", var.label);
            }
            assert_eq!(svg, curves_svg(alloy, &plot_speeds()), "deterministic");
        }
        // Degenerate speed lists still give a document, never a panic.
        assert!(
            curves_svg(Alloy::Al2024T3, &[]).starts_with("<?xml"),
            "empty"
        );
        assert!(
            curves_svg(Alloy::Al2024T3, &[f64::NAN, -3.0]).starts_with("<?xml"),
            "bad speeds"
        );
    }
}
