//! Section 3, inputs: each dispersed input as the study specifies it and as the kept samples
//! drew it (a histogram over the specified density), and the correlations asked for against
//! those drawn.

use super::ReportInput;
use super::doc::{Block, Cell, Figure, Section, Table, grouped, sci};
use crate::report::svg::{Axis, Color, Dash, Plot, Stroke, Swatch};
use crate::sampling::copula::spearman_of_pearson;
use crate::sampling::dist::Distribution;
use crate::stats::Moments;
use crate::stats::rank::{pearson, ranks};

/// Histogram bins of an input.
const BINS: usize = 40;

pub fn section(input: &ReportInput) -> Section {
    let kept = input.kept;
    let dispersed = kept.dispersed(input.study);
    let mut blocks = vec![Block::Para(format!(
        "The study's inputs as specified, and as the first {} valid samples (the records the run \
         keeps) drew them. Inputs held fixed are left out.",
        grouped(kept.index.len() as u64)
    ))];
    let rows = dispersed
        .iter()
        .map(|(i, v)| {
            let m = Moments::from_block(v, |j| j as u64);
            let extreme =
                |e: Option<(f64, u64)>| e.map_or(Cell::text("-"), |(x, _)| Cell::num(x, 5));
            vec![
                Cell::text(i.name),
                Cell::text(i.unit),
                Cell::text(describe(&i.dist)),
                Cell::num(i.dist.mean(), 5),
                Cell::num(m.mean(), 5),
                Cell::num(m.sd(), 4),
                extreme(m.min()),
                extreme(m.max()),
            ]
        })
        .collect();
    blocks.push(Block::Table(Table {
        head: [
            "input",
            "unit",
            "distribution (specified)",
            "mean (specified)",
            "mean (sampled)",
            "sd (sampled)",
            "min (sampled)",
            "max (sampled)",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    }));
    if let Some(t) = correlation_table(input) {
        blocks.push(Block::Para(
            "Correlations asked for (the Gaussian copula keeps each marginal) against the \
             Spearman rank correlation of the kept samples; a Pearson coefficient of the normal \
             scores r is the Spearman coefficient (6/π) asin(r/2)."
                .into(),
        ));
        blocks.push(Block::Table(t));
    }
    let figures = dispersed
        .iter()
        .filter_map(|(i, v)| {
            let svg = histogram(i.name, i.unit, &i.dist, v)?;
            Some(Figure {
                name: format!("input_{}", i.name),
                svg,
                alt: format!(
                    "Histogram of input {} from {} kept samples in {BINS} bins, with the density \
                     of {} over it.",
                    i.name,
                    v.len(),
                    describe(&i.dist)
                ),
                caption: format!("Input {}: sampled against specified", i.name),
            })
        })
        .collect();
    blocks.push(Block::Figures(figures));
    Section {
        id: "inputs",
        title: "Inputs".into(),
        blocks,
    }
}

/// A distribution as a study writes it, in short.
pub fn describe(d: &Distribution) -> String {
    let s = |x: f64| sci(x, 4);
    match *d {
        Distribution::Fixed(v) => format!("fixed {}", s(v)),
        Distribution::Uniform { min, max } => format!("uniform [{}, {}]", s(min), s(max)),
        Distribution::Normal { mean, sd } => format!("normal (mean {}, sd {})", s(mean), s(sd)),
        Distribution::LogNormal { mu, sigma } => {
            format!("lognormal (ln x: mean {}, sd {})", s(mu), s(sigma))
        }
        Distribution::TruncatedNormal { mean, sd, min, max } => format!(
            "normal (mean {}, sd {}) in [{}, {}]",
            s(mean),
            s(sd),
            s(min),
            s(max)
        ),
        Distribution::Triangular { min, mode, max } => {
            format!("triangular [{}, {}], mode {}", s(min), s(max), s(mode))
        }
    }
}

fn correlation_table(input: &ReportInput) -> Option<Table> {
    let c = input.study.correlation()?;
    let inputs = input.study.inputs();
    let rows = c
        .pairs()
        .iter()
        .filter_map(|&(a, b, r)| {
            let (x, y) = (
                input.kept.column(inputs[a].name)?,
                input.kept.column(inputs[b].name)?,
            );
            let as_f64 = |v: &[f32]| ranks(&v.iter().map(|&x| f64::from(x)).collect::<Vec<_>>());
            let sampled = pearson(&as_f64(x), &as_f64(y));
            let spearman = if c.is_spearman() {
                r
            } else {
                spearman_of_pearson(r)
            };
            Some(vec![
                Cell::text(format!("{} – {}", inputs[a].name, inputs[b].name)),
                Cell::text(if c.is_spearman() {
                    "spearman"
                } else {
                    "pearson (normal scores)"
                }),
                Cell::num(r, 4),
                Cell::num(spearman, 4),
                Cell::num(sampled, 4),
            ])
        })
        .collect();
    Some(Table {
        head: [
            "pair",
            "method",
            "specified",
            "specified, as Spearman",
            "Spearman (sampled)",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    })
}

/// The histogram of an input's kept values (as a density) with the specified distribution's
/// density over each bin, `(F(b) - F(a)) / (b - a)`, drawn as a step line.
fn histogram(name: &str, unit: &str, dist: &Distribution, v: &[f32]) -> Option<String> {
    let (lo, hi) = v
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(f64::from(x)), b.max(f64::from(x)))
        });
    let pad = 0.02 * (hi - lo);
    let (lo, hi) = (lo - pad, hi + pad);
    let width = (hi - lo) / BINS as f64;
    let mut counts = [0u64; BINS];
    for &x in v {
        counts[(((f64::from(x) - lo) / width) as usize).min(BINS - 1)] += 1;
    }
    let n = v.len() as f64;
    let edge = |i: usize| lo + i as f64 * width;
    let density: Vec<f64> = counts.iter().map(|&c| c as f64 / (n * width)).collect();
    let expected: Vec<f64> = (0..BINS)
        .map(|i| (dist.cdf(edge(i + 1)) - dist.cdf(edge(i))) / width)
        .collect();
    let top = density.iter().chain(&expected).copied().fold(0.0, f64::max) * 1.15;
    let label = if unit == "1" || unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    };
    let x = Axis::linear(&label, lo, hi).ok()?;
    let y = Axis::linear("probability density", 0.0, top.max(f64::MIN_POSITIVE)).ok()?;
    let mut p = Plot::new(&format!("Input {name}"), x, y);
    let fill = Color::rgb(120, 160, 200);
    for (i, d) in density.iter().enumerate() {
        p.polygon(
            &[
                (edge(i), 0.0),
                (edge(i + 1), 0.0),
                (edge(i + 1), *d),
                (edge(i), *d),
            ],
            fill,
            0.85,
        );
    }
    p.legend_entry(&format!("{} samples", v.len()), Swatch::Fill(fill));
    let line = Stroke {
        color: Color::rgb(190, 30, 30),
        width: 2.0,
        dash: Dash::Solid,
    };
    let steps: Vec<(f64, f64)> = expected
        .iter()
        .enumerate()
        .flat_map(|(i, &d)| [(edge(i), d), (edge(i + 1), d)])
        .collect();
    p.polyline(&steps, line);
    p.legend_entry("specified", Swatch::Line(line));
    Some(p.render())
}
