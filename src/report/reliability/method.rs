//! The report of a method run (FORM, importance sampling, subset simulation, Sobol' indices):
//! the verdict, a section for the method with its tables and charts, and the provenance, from
//! the method's summary.json.

use super::Report;
use super::bars::{Series, bar_chart};
use super::doc::{Block, Cell, Figure, Section, Table, grouped, sci};
use super::{markdown, page};
use crate::report::method_summary::MethodSummary;
use crate::report::svg::{Axis, Color};

/// Significant digits of a probability.
const DIGITS: usize = 4;

/// Build the report of a method run.
pub fn build(s: &MethodSummary, study_toml: &str, build_commit: &str) -> Report {
    let mut sections = vec![verdict(s)];
    sections.extend(form(s));
    sections.extend(importance(s));
    sections.extend(subset(s));
    sections.extend(sobol(s));
    sections.push(provenance(s, study_toml, build_commit));
    let title = format!("Reliability report: {} ({})", s.study, s.method);
    Report {
        html: page::html(&title, None, &sections),
        markdown: markdown::markdown(&title, None, &sections),
        figures: markdown::figure_files(&sections),
    }
}

fn limit_words(s: &MethodSummary) -> String {
    s.limit_state.as_ref().map_or(String::new(), |l| {
        format!("{} ({}; margin {})", l.prose, l.id, l.margin)
    })
}

fn interval(ci: [f64; 2]) -> String {
    format!("[{}, {}]", sci(ci[0], DIGITS), sci(ci[1], DIGITS))
}

fn verdict(s: &MethodSummary) -> Section {
    let mut blocks = Vec::new();
    let ls = limit_words(s);
    if let Some(i) = &s.importance {
        let e = &i.estimate;
        blocks.push(Block::Callout(format!(
            "P({ls}) = {} by importance sampling, 95% CI {} (CoV {}), from {} samples around the design point ({} failures, effective sample size {}).",
            sci(e.probability, DIGITS),
            interval(e.ci95),
            sci(e.cov, 3),
            grouped(i.sums.samples),
            grouped(i.sums.failures),
            grouped(e.ess.round() as u64)
        )));
    }
    if let Some(r) = &s.subset {
        blocks.push(Block::Callout(if r.converged {
            format!(
                "P({ls}) = {} by subset simulation, 95% CI {} (CoV {}, Au-Beck), in {} levels of {} samples.",
                sci(r.probability, DIGITS),
                interval(r.ci95),
                sci(r.cov, 3),
                r.levels.len(),
                grouped(r.level_samples)
            )
        } else {
            format!(
                "Subset simulation did not reach the failure domain of {ls} in {} levels: P is at most {} (the probability below the last threshold).",
                r.levels.len(),
                sci(r.ci95[1], DIGITS)
            )
        }));
    }
    if let Some(f) = &s.form {
        let r = &f.result;
        blocks.push(Block::Callout(if r.converged {
            let sorm = r.sorm.as_ref().map_or(String::new(), |so| {
                let show = |p: Option<f64>| p.map_or("not applicable".into(), |p| sci(p, DIGITS));
                format!("; SORM: Breitung {}, Hohenbichler-Rackwitz {}", show(so.p_breitung), show(so.p_hohenbichler))
            });
            format!(
                "FORM for {ls}: reliability index beta = {}, P_FORM = Phi(-beta) = {}{sorm}. FORM linearizes the margin at the design point: an approximation without an interval.",
                sci(r.beta, 7),
                sci(r.p_form, DIGITS)
            )
        } else {
            format!(
                "FORM did not converge for {ls}: {}. The values below are the last iterate, not a design point.",
                r.message.as_deref().unwrap_or("")
            )
        }));
    }
    if let Some(so) = &s.sobol_indices {
        for (name, ix) in &so.outputs {
            let top = ix
                .total
                .iter()
                .zip(&s.standard_inputs)
                .max_by(|a, b| a.0.value.total_cmp(&b.0.value));
            if let Some((t, input)) = top {
                blocks.push(Block::Callout(format!(
                    "{name}: the input with the largest total Sobol' index is {input} (T = {}, 95% CI {}).",
                    sci(t.value, 3),
                    interval(t.ci95)
                )));
            }
        }
    }
    blocks.push(Block::Para(format!(
        "Method {} on model {}, {} model evaluations in all, on the {} backend.",
        s.method,
        s.model,
        grouped(s.evaluations),
        s.backend
    )));
    Section {
        id: "verdict",
        title: "Verdict".into(),
        blocks,
    }
}

fn form(s: &MethodSummary) -> Option<Section> {
    let f = s.form.as_ref()?;
    let r = &f.result;
    let value_of = |name: &str| {
        f.design_point_inputs
            .iter()
            .find(|(n, _)| n == name)
            .map_or(f64::NAN, |(_, x)| *x)
    };
    let rows = s
        .standard_inputs
        .iter()
        .enumerate()
        .map(|(i, name)| {
            vec![
                Cell::text(name.clone()),
                Cell::num(r.importance[i], 4),
                Cell::num(r.alpha[i], 4),
                Cell::num(r.design_point[i], 5),
                Cell::num(value_of(name), 6),
            ]
        })
        .collect();
    let mut blocks = vec![
        Block::Para(format!(
            "The design point u* is the failure point nearest the origin of the standard space (iHL-RF, {} iterations, {} evaluations, converged: {}; g at the origin {}, at u* {}). The importance factor alpha_i^2 is input i's share of the variance of the margin linearized there.",
            r.iterations,
            grouped(r.evaluations),
            r.converged,
            sci(r.g_origin, 4),
            sci(r.g_design, 3)
        )),
        Block::Table(Table {
            head: ["input", "alpha^2", "alpha", "u*", "x* (study units)"]
                .map(String::from)
                .to_vec(),
            rows,
        }),
    ];
    let names = s.standard_inputs.clone();
    let series = [Series {
        label: "alpha^2".into(),
        color: Color::rgb(40, 80, 160),
        values: r.importance.iter().map(|&a| Some((a, None))).collect(),
    }];
    if let Some(svg) = Axis::linear("importance factor alpha^2", 0.0, 1.0)
        .ok()
        .and_then(|x| bar_chart("FORM importance factors", x, &names, &series))
    {
        blocks.push(Block::Figures(vec![Figure {
            name: "form-importance".into(),
            svg,
            alt: format!(
                "Bar chart of the importance factors alpha^2 of {}: {}.",
                names.join(", "),
                r.importance
                    .iter()
                    .map(|a| format!("{a:.3}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            caption: "FORM importance factors alpha_i^2 (they sum to 1)".into(),
        }]));
    }
    if let Some(so) = &r.sorm {
        let show =
            |p: Option<f64>| p.map_or(Cell::text("not applicable"), |p| Cell::num(p, DIGITS));
        blocks.push(Block::Table(Table {
            head: ["SORM", "value"].map(String::from).to_vec(),
            rows: vec![
                vec![
                    Cell::text("principal curvatures"),
                    Cell::text(
                        so.curvatures
                            .iter()
                            .map(|k| sci(*k, 4))
                            .collect::<Vec<_>>()
                            .join(", "),
                    ),
                ],
                vec![Cell::text("P (Breitung)"), show(so.p_breitung)],
                vec![
                    Cell::text("P (Hohenbichler-Rackwitz)"),
                    show(so.p_hohenbichler),
                ],
            ],
        }));
    }
    Some(Section {
        id: "form",
        title: "FORM and SORM".into(),
        blocks,
    })
}

fn importance(s: &MethodSummary) -> Option<Section> {
    let i = s.importance.as_ref()?;
    let e = &i.estimate;
    let row = |k: &str, c: Cell| vec![Cell::text(k), c];
    Some(Section {
        id: "importance",
        title: "Importance sampling".into(),
        blocks: vec![
            Block::Para(format!(
                "Samples u = c + z around the center c ({}), z standard normal from the sample's counter, each weighted by phi(u) / phi(u - c). The interval is P -/+ 1.96 standard errors.",
                if i.center_from == "form" {
                    "FORM's design point"
                } else {
                    "given in the study"
                }
            )),
            Block::Table(Table {
                head: vec!["".into(), "".into()],
                rows: vec![
                    row("P", Cell::num(e.probability, DIGITS)),
                    row("standard error", Cell::num(e.std_error, 3)),
                    row("CoV", Cell::num(e.cov, 3)),
                    row("95% CI", Cell::text(interval(e.ci95))),
                    row("samples", Cell::count(i.sums.samples)),
                    row("failures", Cell::count(i.sums.failures)),
                    row("invalid samples (not failing)", Cell::count(i.sums.invalid)),
                    row("effective sample size", Cell::num(e.ess, 4)),
                    row(
                        "center (standard space)",
                        Cell::text(
                            i.center
                                .iter()
                                .map(|c| format!("{c:.4}"))
                                .collect::<Vec<_>>()
                                .join(", "),
                        ),
                    ),
                ],
            }),
        ],
    })
}

fn subset(s: &MethodSummary) -> Option<Section> {
    let r = s.subset.as_ref()?;
    let rows = r
        .levels
        .iter()
        .enumerate()
        .map(|(l, lv)| {
            vec![
                Cell::count(l as u64),
                Cell::num(lv.threshold, 5),
                Cell::num(lv.probability, 4),
                Cell::num(lv.acceptance, 3),
                Cell::num(lv.gamma, 3),
                Cell::num(lv.cov, 3),
            ]
        })
        .collect();
    Some(Section {
        id: "subset",
        title: "Subset simulation".into(),
        blocks: vec![
            Block::Para(format!(
                "Levels g <= b of decreasing thresholds, each holding a fraction p of the last level's samples, grown by component-wise Metropolis chains; the last threshold is 0. P = {} (CoV {} with the levels taken as uncorrelated, Au and Beck's estimate; {} if they were fully correlated, their bound: over many levels of slowly mixing chains the true spread lies between the two), 95% CI {}, {} model evaluations.",
                sci(r.probability, DIGITS),
                sci(r.cov, 3),
                sci(r.cov_correlated_levels, 3),
                interval(r.ci95),
                grouped(r.evaluations)
            )),
            Block::Table(Table {
                head: ["level", "threshold b", "p", "acceptance", "gamma", "CoV"]
                    .map(String::from)
                    .to_vec(),
                rows,
            }),
        ],
    })
}

fn sobol(s: &MethodSummary) -> Option<Section> {
    let so = s.sobol_indices.as_ref()?;
    let mut blocks = vec![Block::Para(format!(
        "First-order indices S (Saltelli 2010) and total indices T (Jansen 1999) from {} rows of A, B and the AB_i ({} design), 95% intervals from {} bootstrap resamples of the rows.",
        grouped(so.rows),
        so.design,
        so.bootstrap
    ))];
    let names = s.standard_inputs.clone();
    for (k, (name, ix)) in so.outputs.iter().enumerate() {
        let rows = names
            .iter()
            .zip(ix.first.iter().zip(&ix.total))
            .map(|(n, (f, t))| {
                vec![
                    Cell::text(n.clone()),
                    Cell::num(f.value, 3),
                    Cell::text(interval(f.ci95)),
                    Cell::num(t.value, 3),
                    Cell::text(interval(t.ci95)),
                ]
            })
            .collect();
        blocks.push(Block::Table(Table {
            head: [
                format!("{name}: input"),
                "S".into(),
                "S 95% CI".into(),
                "T".into(),
                "T 95% CI".into(),
            ]
            .to_vec(),
            rows,
        }));
        let bar = |e: &crate::methods::sobol::IndexEstimate| {
            Some((e.value, Some((e.ci95[0], e.ci95[1]))))
        };
        let series = [
            Series {
                label: "first order S".into(),
                color: Color::rgb(40, 80, 160),
                values: ix.first.iter().map(bar).collect(),
            },
            Series {
                label: "total T".into(),
                color: Color::rgb(150, 180, 215),
                values: ix.total.iter().map(bar).collect(),
            },
        ];
        let hi = ix.total.iter().map(|e| e.ci95[1]).fold(1.0f64, f64::max);
        let lo = ix.first.iter().map(|e| e.ci95[0]).fold(0.0f64, f64::min);
        if let Some(svg) = Axis::linear("Sobol' index", lo, hi)
            .ok()
            .and_then(|x| bar_chart(&format!("Sobol' indices of {name}"), x, &names, &series))
        {
            blocks.push(Block::Figures(vec![Figure {
                name: format!("sobol-{k}"),
                svg,
                alt: format!(
                    "Bar chart of the first-order and total Sobol' indices of {name} for {}: S = {}; T = {}.",
                    names.join(", "),
                    ix.first.iter().map(|e| format!("{:.3}", e.value)).collect::<Vec<_>>().join(", "),
                    ix.total.iter().map(|e| format!("{:.3}", e.value)).collect::<Vec<_>>().join(", ")
                ),
                caption: format!("Sobol' indices of {name} ({} rows used), with 95% bootstrap intervals", grouped(ix.rows)),
            }]));
        }
    }
    Some(Section {
        id: "sobol",
        title: "Sobol' indices".into(),
        blocks,
    })
}

fn provenance(s: &MethodSummary, study_toml: &str, build_commit: &str) -> Section {
    let row = |k: &str, v: String| vec![Cell::text(k), Cell::text(v)];
    Section {
        id: "provenance",
        title: "Provenance".into(),
        blocks: vec![
            Block::Table(Table {
                head: vec!["".into(), "".into()],
                rows: vec![
                    row(
                        "tool",
                        format!("dispersion {} (build {build_commit})", s.tool_version),
                    ),
                    row("study", s.study.clone()),
                    row("study hash", s.study_hash.clone()),
                    row("model", s.model.clone()),
                    row("method", s.method.clone()),
                    row("seed", s.seed.to_string()),
                    row("backend", s.backend.clone()),
                    row(
                        "adapter",
                        format!(
                            "{} ({}, {}, {})",
                            s.adapter.name,
                            s.adapter.device_type,
                            s.adapter.backend,
                            s.adapter.driver
                        ),
                    ),
                    vec![Cell::text("model evaluations"), Cell::count(s.evaluations)],
                ],
            }),
            Block::Para(
                "The resolved study (every default filled in), which reproduces the run:".into(),
            ),
            Block::Verbatim("toml", study_toml.to_string()),
        ],
    }
}
