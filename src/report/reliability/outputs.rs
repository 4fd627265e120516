//! Section 4, outputs: each output's histogram and exceedance curve (1 - ECDF, log scale) from
//! the values the run kept, with the limit lines drawn, and the quantile table.

use super::ReportInput;
use super::doc::{Block, Cell, Figure, Section, Table, grouped, sci};
use crate::report::summary::OutputStats;
use crate::report::svg::{Anchor, Axis, Color, Dash, Plot, Stroke, Swatch, TextStyle};
use rayon::prelude::*;

/// Histogram bins over the central range.
const BINS: usize = 60;
/// The histogram and the exceedance curve span the values from this quantile to its
/// complement, widened to take in the limit lines: the far tails would squeeze everything else
/// into one bin.
const CENTRAL: f64 = 0.001;
/// The same for an output without a mean (T ~ 1/lambda), whose tails reach far further.
const CENTRAL_HEAVY: f64 = 0.01;
/// Points of an exceedance curve, log-spaced in the exceedance probability.
const CURVE_POINTS: usize = 400;

pub fn section(input: &ReportInput) -> Section {
    let s = input.summary;
    let sorted: Vec<Vec<f32>> = input.values.par_iter().map(|v| sorted_finite(v)).collect();
    let mut blocks = vec![Block::Para(format!(
        "Histograms and exceedance curves are of the first {} valid samples' values that the run \
         kept (non-finite values left out); the moments and extremes below are over all {} \
         valid samples.",
        grouped(s.quantile_samples),
        grouped(s.valid)
    ))];
    blocks.push(Block::Table(quantile_table(input)));
    for o in s.outputs.iter().filter(|o| !o.moments_reliable) {
        if let Some(why) = &o.moments_note {
            blocks.push(Block::Para(format!(
                "{}: mean and sd unreliable ({why}); its plots span its central {}%.",
                o.name,
                100.0 * (1.0 - 2.0 * CENTRAL_HEAVY)
            )));
        }
    }
    for (o, v) in s.outputs.iter().zip(&sorted) {
        let unit = unit(&o.name, &s.t_unit);
        let lines: Vec<(f64, String)> = input
            .boundaries
            .iter()
            .filter(|(_, col, _)| *col == o.name)
            .map(|(id, _, at)| (*at, format!("limit of {id}: {} = {}", o.name, sci(*at, 4))))
            .collect();
        let central = if o.moments_reliable {
            CENTRAL
        } else {
            CENTRAL_HEAVY
        };
        let Some(range) = range(v, &lines, central) else {
            blocks.push(Block::Para(format!(
                "{}: no finite value spread to plot.",
                o.name
            )));
            continue;
        };
        let shown = Shown {
            o,
            v,
            range,
            lines: &lines,
            unit,
        };
        let mut figures = Vec::new();
        if let Some(svg) = histogram(&shown) {
            figures.push(Figure {
                name: format!("histogram_{}", o.name),
                svg,
                alt: format!(
                    "Histogram of {} over [{}, {}] in {BINS} bins; median {}, mean {}{}.",
                    o.name,
                    sci(range.0, 4),
                    sci(range.1, 4),
                    sci(median(v), 4),
                    sci(o.mean, 4),
                    limit_words(&lines)
                ),
                caption: format!("Distribution of {}", o.name),
            });
        }
        if let Some(svg) = exceedance(&shown) {
            figures.push(Figure {
                name: format!("exceedance_{}", o.name),
                svg,
                alt: format!(
                    "Exceedance probability P({} > x) on a log scale, from 1 down to 1/{}{}.",
                    o.name,
                    v.len(),
                    limit_words(&lines)
                ),
                caption: format!("Exceedance of {}", o.name),
            });
        }
        blocks.push(Block::Figures(figures));
    }
    Section {
        id: "outputs",
        title: "Outputs".into(),
        blocks,
    }
}

/// The finite values of `v` in order, sorted as integer keys whose order is the floats'
/// (`f32::total_cmp`'s): about twice as fast as a sort with a float comparison.
fn sorted_finite(v: &[f32]) -> Vec<f32> {
    const SIGN: u32 = 0x8000_0000;
    let mut keys: Vec<u32> = v
        .iter()
        .filter(|x| x.is_finite())
        .map(|x| {
            let b = x.to_bits();
            if b & SIGN != 0 { !b } else { b | SIGN }
        })
        .collect();
    keys.sort_unstable();
    keys.into_iter()
        .map(|k| f32::from_bits(if k & SIGN != 0 { k & !SIGN } else { !k }))
        .collect()
}

/// The unit of an output, for axis labels ("" for a dimensionless group).
fn unit<'a>(name: &str, t_unit: &'a str) -> &'a str {
    match name {
        "T" | "T_abs_min" | "P" | "T_fit" | "T_37" | "T_lin" | "P_lin" | "P_star" => t_unit,
        "q_t" => "m",
        "u_p" | "v0" => "m/s",
        "p_s" => "Pa",
        "k_min" => "N m/rad",
        _ => "",
    }
}

fn label(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

fn limit_words(lines: &[(f64, String)]) -> String {
    lines.iter().map(|(_, l)| format!("; {l}")).collect()
}

fn median(v: &[f32]) -> f64 {
    f64::from(v[v.len() / 2])
}

/// The x range of an output's plots: [q(central), q(1 - central)] of its kept values, widened
/// to the limit lines; `None` when it has no spread.
fn range(v: &[f32], lines: &[(f64, String)], central: f64) -> Option<(f64, f64)> {
    if v.is_empty() {
        return None;
    }
    let at = |q: f64| f64::from(v[((v.len() - 1) as f64 * q).round() as usize]);
    let (mut lo, mut hi) = (at(central), at(1.0 - central));
    for (x, _) in lines {
        lo = lo.min(*x);
        hi = hi.max(*x);
    }
    let pad = 0.03 * (hi - lo);
    (hi > lo).then_some((lo - pad, hi + pad))
}

/// An output as its two plots show it: its sorted finite kept values over `range`, with its
/// limit lines (value, legend text).
struct Shown<'a> {
    o: &'a OutputStats,
    v: &'a [f32],
    range: (f64, f64),
    lines: &'a [(f64, String)],
    unit: &'a str,
}

fn limit_stroke() -> Stroke {
    Stroke {
        color: Color::rgb(190, 30, 30),
        width: 2.0,
        dash: Dash::Dashed,
    }
}

fn draw_limits(p: &mut Plot, lines: &[(f64, String)], y: (f64, f64)) {
    for (x, text) in lines {
        p.polyline(&[(*x, y.0), (*x, y.1)], limit_stroke());
        p.legend_entry(text, Swatch::Line(limit_stroke()));
    }
}

fn histogram(shown: &Shown) -> Option<String> {
    let &Shown {
        o,
        v,
        range: (lo, hi),
        lines,
        unit,
    } = shown;
    let width = (hi - lo) / BINS as f64;
    let mut counts = [0u64; BINS];
    for &x in v {
        let x = f64::from(x);
        if (lo..hi).contains(&x) {
            counts[(((x - lo) / width) as usize).min(BINS - 1)] += 1;
        }
    }
    // Probability density, so that the axis reads the same for any number of samples.
    let n = v.len() as f64;
    let density: Vec<f64> = counts.iter().map(|&c| c as f64 / (n * width)).collect();
    let top = density.iter().copied().fold(0.0, f64::max) * 1.12;
    let x = Axis::linear(&label(&o.name, unit), lo, hi).ok()?;
    let y_label = if unit.is_empty() {
        "probability density".to_string()
    } else {
        format!("probability density (1/{unit})")
    };
    let y = Axis::linear(&y_label, 0.0, top.max(f64::MIN_POSITIVE)).ok()?;
    let mut p = Plot::new(&format!("Distribution of {}", o.name), x, y);
    let fill = Color::rgb(90, 130, 190);
    for (i, d) in density.iter().enumerate() {
        let (a, b) = (lo + i as f64 * width, lo + (i + 1) as f64 * width);
        p.polygon(&[(a, 0.0), (b, 0.0), (b, *d), (a, *d)], fill, 0.85);
    }
    let outside = v
        .iter()
        .filter(|&&x| !(lo..hi).contains(&f64::from(x)))
        .count();
    p.legend_entry(
        &format!("{} kept values ({} outside the axis)", v.len(), outside),
        Swatch::Fill(fill),
    );
    draw_limits(&mut p, lines, (0.0, top));
    if o.moments_reliable {
        let mean = Stroke {
            color: Color::BLACK,
            width: 1.5,
            dash: Dash::Dotted,
        };
        p.polyline(&[(o.mean, 0.0), (o.mean, top)], mean);
        p.legend_entry(&format!("mean {}", sci(o.mean, 4)), Swatch::Line(mean));
    }
    Some(p.render())
}

fn exceedance(shown: &Shown) -> Option<String> {
    let &Shown {
        o,
        v,
        range: (lo, hi),
        lines,
        unit,
    } = shown;
    let n = v.len();
    let floor = 1.0 / n as f64;
    // P(X >= v[i]) = (n - i) / n (at least 1/n, on the log axis); points log-spaced in it,
    // down to the largest value.
    let mut pts: Vec<(f64, f64)> = (0..=CURVE_POINTS)
        .map(|k| {
            let p = floor.powf(k as f64 / CURVE_POINTS as f64);
            let i = (n as f64 * (1.0 - p)).floor() as usize;
            let i = i.min(n - 1);
            (f64::from(v[i]), ((n - i) as f64 / n as f64).max(floor))
        })
        .collect();
    pts.dedup();
    let x = Axis::linear(&label(&o.name, unit), lo, hi).ok()?;
    let y = Axis::log10(&format!("P({} > x)", o.name), floor, 1.0).ok()?;
    let mut p = Plot::new(&format!("Exceedance of {}", o.name), x, y);
    let curve = Stroke {
        color: Color::rgb(20, 50, 120),
        width: 2.0,
        dash: Dash::Solid,
    };
    // A step curve: the exceedance holds until the next value.
    let mut steps = Vec::with_capacity(2 * pts.len());
    for w in pts.windows(2) {
        steps.push(w[0]);
        steps.push((w[1].0, w[0].1));
    }
    if let Some(last) = pts.last() {
        steps.push(*last);
    }
    p.polyline(&steps, curve);
    p.legend_entry(
        &format!("1 \u{2212} ECDF of {n} kept values"),
        Swatch::Line(curve),
    );
    draw_limits(&mut p, lines, (floor, 1.0));
    for (x, _) in lines {
        let beyond = v.partition_point(|&y| f64::from(y) <= *x);
        let frac = (n - beyond) as f64 / n as f64;
        p.text(
            *x,
            floor.sqrt(),
            &format!(" P(> limit) = {}", sci(frac, 3)),
            TextStyle {
                anchor: Anchor::Start,
                halo: true,
                ..TextStyle::default()
            },
        );
    }
    Some(p.render())
}

fn quantile_table(input: &ReportInput) -> Table {
    let outputs = &input.summary.outputs;
    let levels: Vec<f64> = outputs
        .first()
        .map(|o| o.quantiles.iter().map(|q| q.0).collect())
        .unwrap_or_default();
    let mut head: Vec<String> = ["output", "n", "mean", "sd", "min", "max"]
        .map(String::from)
        .to_vec();
    head.extend(levels.iter().map(|l| format!("q{l}")));
    let rows = outputs
        .iter()
        .map(|o| {
            let mut row = vec![
                Cell::text(label(&o.name, unit(&o.name, &input.summary.t_unit))),
                Cell::count(o.n),
            ];
            if o.moments_reliable {
                row.extend([Cell::num(o.mean, 5), Cell::num(o.sd, 4)]);
            } else {
                row.extend([Cell::text("unreliable"), Cell::text("unreliable")]);
            }
            for m in [o.min, o.max] {
                row.push(m.map_or(Cell::text("-"), |(x, _)| Cell::num(x, 5)));
            }
            row.extend(o.quantiles.iter().map(|q| Cell::num(q.1, 5)));
            row
        })
        .collect();
    Table { head, rows }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_integer_sort_orders_as_total_cmp() {
        let v = [
            3.5f32,
            -0.0,
            0.0,
            -2.0,
            f32::NAN,
            1e-40,
            -1e-40,
            f32::INFINITY,
            -7.25,
            3.5,
        ];
        let mut want: Vec<f32> = v.iter().copied().filter(|x| x.is_finite()).collect();
        want.sort_unstable_by(f32::total_cmp);
        let got = super::sorted_finite(&v);
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
        assert_eq!(
            bits(&got),
            bits(&want),
            "same values, same order, -0 before +0"
        );
    }
}
