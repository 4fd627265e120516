//! Section 5, sensitivity: the Spearman rank correlation and the partial rank correlation
//! (PRCC) of each dispersed input with each limit state's margin and each output, with 95%
//! Fisher-z intervals, from the kept records; a sorted bar chart and a table each.

use super::ReportInput;
use super::bars::{Series, bar_chart};
use super::doc::{Block, Cell, Figure, Section, Table, grouped, sci};
use crate::report::svg::{Axis, Color};
use crate::stats::rank::{
    correlation_matrix, fisher_interval, partial_correlations, pearson, ranks,
};
use rayon::prelude::*;

/// One coefficient with its interval.
#[derive(Debug, Clone, Copy)]
struct Coefficient {
    r: f64,
    ci: Option<(f64, f64)>,
}

/// The sensitivity of one quantity to each input.
struct Target {
    name: String,
    what: String,
    n: usize,
    /// (input, Spearman, PRCC), sorted by |PRCC|, largest first. No PRCC where the inputs'
    /// ranks determine the quantity's (their correlation matrix is singular): sorted by
    /// |Spearman| then.
    rows: Vec<(String, Coefficient, Option<Coefficient>)>,
}

pub fn section(input: &ReportInput) -> Section {
    let kept = input.kept;
    let dispersed = kept.dispersed(input.study);
    let names: Vec<String> = dispersed.iter().map(|(i, _)| i.name.to_string()).collect();
    let xs: Vec<Vec<f64>> = dispersed
        .iter()
        .map(|(_, v)| v.iter().map(|&x| f64::from(x)).collect())
        .collect();
    let mut wanted: Vec<(String, String, Vec<f64>)> = Vec::new();
    for (l, k) in input.summary.limit_states.iter().zip(&kept.limits) {
        if let Some((formula, m)) = &k.margin {
            wanted.push((
                format!("margin of {}", l.id),
                format!("margin {formula} (negative: {})", l.limit_state),
                m.clone(),
            ));
        }
    }
    for o in &input.summary.outputs {
        if let Some(v) = kept.column(&o.name) {
            let y = v.iter().map(|&x| f64::from(x)).collect();
            wanted.push((o.name.clone(), format!("output {}", o.name), y));
        }
    }
    let ranked: Vec<Vec<f64>> = xs.par_iter().map(|x| ranks(x)).collect();
    let all = Inputs {
        names: &names,
        xs: &xs,
        ranked: &ranked,
        cxx: correlation_matrix(&ranked),
    };
    let targets: Vec<Target> = wanted
        .into_par_iter()
        .filter_map(|(name, what, y)| target(&all, name, what, &y))
        .collect();
    let mut blocks = vec![Block::Para(format!(
        "Rank correlations of each dispersed input with each limit state's margin and each \
         output, over the first {} valid samples the run kept (samples with a NaN value of the \
         quantity left out). Spearman's coefficient measures the monotone association alone; \
         the PRCC removes the linear effect of the other inputs' ranks first. 95% intervals from \
         Fisher's z, with n − 3 degrees of freedom (Spearman) and n − 3 − (inputs − 1) (PRCC). \
         Sorted by |PRCC|.",
        grouped(kept.index.len() as u64)
    ))];
    if names.is_empty() || targets.is_empty() {
        blocks.push(Block::Para(
            "No dispersed input or no quantity to correlate.".into(),
        ));
    }
    blocks.push(Block::Tables(
        targets
            .iter()
            .map(|t| (format!("{}, n = {}", t.what, grouped(t.n as u64)), table(t)))
            .collect(),
    ));
    let mut figures = Vec::new();
    for t in &targets {
        if let Some(svg) = chart(t) {
            let top: Vec<String> = t
                .rows
                .iter()
                .take(3)
                .map(|(i, s, p)| format!("{i} {}", sci(p.unwrap_or(*s).r, 2)))
                .collect();
            figures.push(Figure {
                name: format!("sensitivity_{}", t.name.replace(' ', "_")),
                svg,
                alt: format!(
                    "Bar chart of the PRCC and Spearman coefficients of each input with {}; the \
                     largest (PRCC, or Spearman where no PRCC): {}.",
                    t.what,
                    top.join(", ")
                ),
                caption: format!("Sensitivity of {}", t.name),
            });
        }
    }
    blocks.push(Block::Figures(figures));
    Section {
        id: "sensitivity",
        title: "Sensitivity".into(),
        blocks,
    }
}

/// The dispersed inputs over every kept sample: values, ranks and the ranks' correlations.
struct Inputs<'a> {
    names: &'a [String],
    xs: &'a [Vec<f64>],
    ranked: &'a [Vec<f64>],
    cxx: Vec<Vec<f64>>,
}

/// The coefficients of `y` (NaN left out) with each input.
fn target(inputs: &Inputs, name: String, what: String, y: &[f64]) -> Option<Target> {
    let keep: Vec<usize> = (0..y.len()).filter(|&j| !y[j].is_nan()).collect();
    let pick = |v: &[f64]| keep.iter().map(|&j| v[j]).collect::<Vec<f64>>();
    // Ranked anew over the samples left, where some are left out.
    let subset: Option<Vec<Vec<f64>>> =
        (keep.len() < y.len()).then(|| inputs.xs.iter().map(|x| ranks(&pick(x))).collect());
    let rx = subset.as_deref().unwrap_or(inputs.ranked);
    let ry = ranks(&pick(y));
    let n = ry.len();
    if n < 10 || rx.is_empty() {
        return None;
    }
    let cxy: Vec<f64> = rx.iter().map(|x| pearson(x, &ry)).collect();
    let cxx = match &subset {
        Some(s) => &correlation_matrix(s),
        None => &inputs.cxx,
    };
    let prcc = partial_correlations(cxx, &cxy);
    let controlled = rx.len() - 1;
    let mut rows: Vec<(String, Coefficient, Option<Coefficient>)> = inputs
        .names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let s = cxy[i];
            (
                name.clone(),
                Coefficient {
                    r: s,
                    ci: fisher_interval(s, n, 0),
                },
                prcc.as_ref().map(|p| Coefficient {
                    r: p[i],
                    ci: fisher_interval(p[i], n, controlled),
                }),
            )
        })
        .collect();
    let key = |row: &(String, Coefficient, Option<Coefficient>)| row.2.unwrap_or(row.1).r.abs();
    rows.sort_by(|a, b| key(b).total_cmp(&key(a)));
    Some(Target {
        name,
        what,
        n,
        rows,
    })
}

fn with_ci(c: &Coefficient) -> String {
    match c.ci {
        Some((lo, hi)) => format!("{} [{}, {}]", sci(c.r, 3), sci(lo, 3), sci(hi, 3)),
        None => sci(c.r, 3),
    }
}

fn table(t: &Target) -> Table {
    Table {
        head: ["input", "Spearman [95%]", "PRCC [95%]"]
            .map(String::from)
            .to_vec(),
        rows: t
            .rows
            .iter()
            .map(|(i, s, p)| {
                vec![
                    Cell::text(i.as_str()),
                    Cell {
                        text: with_ci(s),
                        value: Some(s.r),
                    },
                    match p {
                        Some(p) => Cell {
                            text: with_ci(p),
                            value: Some(p.r),
                        },
                        None => Cell::text("undefined (the inputs determine it)"),
                    },
                ]
            })
            .collect(),
    }
}

/// Horizontal bars, the largest |PRCC| on top: PRCC and Spearman side by side, each with its
/// interval as a whisker.
fn chart(t: &Target) -> Option<String> {
    let names: Vec<String> = t.rows.iter().map(|r| r.0.clone()).collect();
    let x = Axis::linear("rank correlation coefficient", -1.0, 1.0).ok()?;
    let bar = |c: &Coefficient| Some((c.r, c.ci));
    let series = [
        Series {
            label: "PRCC".into(),
            color: Color::rgb(40, 80, 160),
            values: t.rows.iter().map(|r| r.2.as_ref().and_then(bar)).collect(),
        },
        Series {
            label: "Spearman".into(),
            color: Color::rgb(150, 180, 215),
            values: t.rows.iter().map(|r| bar(&r.1)).collect(),
        },
    ];
    bar_chart(&format!("Sensitivity of {}", t.name), x, &names, &series)
}
