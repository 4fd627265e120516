//! Horizontal bar charts with interval whiskers, one band per category (the top row first) and
//! one bar per series in it: the sensitivity coefficients and the methods' importance factors
//! and Sobol' indices.

use crate::report::svg::{Axis, Color, Dash, LegendPlace, Plot, Stroke, Swatch};

/// A bar's value and its interval.
pub type Bar = (f64, Option<(f64, f64)>);

/// One series of bars: a bar per category, `None` where there is none.
pub struct Series {
    pub label: String,
    pub color: Color,
    pub values: Vec<Option<Bar>>,
}

/// The chart `title` of `series` over the categories `names` (top first) on the axis `x`,
/// with a zero line; `None` where the axes cannot be made (no category, an empty range).
pub fn bar_chart(title: &str, x: Axis, names: &[String], series: &[Series]) -> Option<String> {
    let k = names.len();
    // Category 0 of the axis is at the bottom: the rows run downwards.
    let bottom_up: Vec<String> = names.iter().rev().cloned().collect();
    let y = Axis::categories("input", &bottom_up).ok()?;
    let mut p = Plot::new(title, x, y);
    p.set_legend_place(LegendPlace::Outside);
    let whisker = Stroke {
        color: Color::BLACK,
        width: 1.2,
        dash: Dash::Solid,
    };
    let band = 0.76 / series.len().max(1) as f64;
    let mut any_interval = false;
    for row in 0..k {
        let at = (k - 1 - row) as f64;
        for (i, s) in series.iter().enumerate() {
            let Some((v, ci)) = s.values.get(row).copied().flatten() else {
                continue;
            };
            let y1 = at + 0.38 - i as f64 * band;
            let y0 = y1 - band + 0.04;
            p.polygon(&[(0.0, y0), (v, y0), (v, y1), (0.0, y1)], s.color, 1.0);
            if let Some((lo, hi)) = ci {
                let mid = 0.5 * (y0 + y1);
                p.polyline(&[(lo, mid), (hi, mid)], whisker);
                any_interval = true;
            }
        }
    }
    p.polyline(
        &[(0.0, -0.5), (0.0, k as f64 - 0.5)],
        Stroke {
            color: Color::BLACK,
            width: 1.0,
            dash: Dash::Solid,
        },
    );
    for s in series {
        p.legend_entry(&s.label, Swatch::Fill(s.color));
    }
    if any_interval {
        p.legend_entry("95% interval", Swatch::Line(whisker));
    }
    Some(p.render())
}
