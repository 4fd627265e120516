//! The reliability report of a run: its verdict, convergence, inputs, outputs, sensitivity,
//! worst and boundary cases, model views and provenance as one self-contained HTML page (inline
//! SVG and CSS, no script, print CSS) and as Markdown with the figures as SVG files beside it.
//! Built from plain data that the command layer reads from a run folder (or holds at the end of
//! a run); the numbers are the summary's.

mod bars;
mod cases;
mod convergence;
mod doc;
mod inputs;
mod markdown;
pub mod method;
mod outputs;
mod page;
mod provenance;
mod sensitivity;
mod verdict;
mod views;

use crate::report::summary::Summary;
use crate::study::Study;

/// Everything a report shows.
pub struct ReportInput<'a> {
    pub summary: &'a Summary,
    /// study.resolved.toml, verbatim.
    pub study_toml: &'a str,
    /// The running counts after each block, in block order.
    pub history: &'a [HistoryPoint],
    /// The values kept of each of `summary.outputs`, in its order (the first valid ones).
    pub values: &'a [Vec<f32>],
    /// Limit lines: (limit state id, output, value at the boundary).
    pub boundaries: &'a [(String, String, f64)],
    /// The records kept of the first valid samples.
    pub kept: &'a Kept<'a>,
    /// The study, for its inputs as specified and its model.
    pub study: &'a Study,
    /// The run folder, as `dispersion sample` takes it.
    pub run_dir: &'a str,
    /// The run folder's phase (`complete`, `interrupted`, ...).
    pub phase: &'a str,
    /// The build's commit (`unknown` outside a git checkout).
    pub build_commit: &'a str,
}

/// The records a run kept of its first valid samples, in columns.
pub struct Kept<'a> {
    /// Global sample indexes (below `summary.samples`: samples.csv's index).
    pub index: &'a [u64],
    /// Every float column of the records, inputs first: name and values.
    pub columns: Vec<(&'a str, &'a [f32])>,
    /// Each limit state's failures and margin, in the summary's order.
    pub limits: Vec<KeptLimit>,
}

/// One limit state over the kept records.
pub struct KeptLimit {
    pub failed: Vec<bool>,
    /// The margin's formula and values (negative in failure), where the limit state has one.
    pub margin: Option<(String, Vec<f64>)>,
}

impl Kept<'_> {
    /// The values of column `name`.
    pub fn column(&self, name: &str) -> Option<&[f32]> {
        self.columns.iter().find(|c| c.0 == name).map(|c| c.1)
    }

    /// The inputs of `study` that vary, with their kept values.
    pub fn dispersed<'s>(&self, study: &'s Study) -> Vec<(&'s crate::study::Input, &[f32])> {
        study
            .inputs()
            .iter()
            .filter(|i| !i.dist.is_fixed())
            .filter_map(|i| self.column(i.name).map(|v| (i, v)))
            .collect()
    }
}

/// The counts of a run after one more block.
#[derive(Debug, Clone, PartialEq)]
pub struct HistoryPoint {
    pub samples: u64,
    pub valid: u64,
    /// Failures of each limit state, in the summary's order.
    pub failures: Vec<u64>,
}

/// A built report.
pub struct Report {
    pub html: String,
    pub markdown: String,
    /// The figures of report.md: (file name, SVG document).
    pub figures: Vec<(String, String)>,
}

/// Build the report.
pub fn build(input: &ReportInput) -> Report {
    let sections = vec![
        verdict::section(input),
        convergence::section(input),
        inputs::section(input),
        outputs::section(input),
        sensitivity::section(input),
        cases::section(input),
        views::section(input),
        provenance::section(input),
    ];
    let title = format!("Reliability report: {}", input.summary.study);
    let banner = banner(input);
    Report {
        html: page::html(&title, banner.as_deref(), &sections),
        markdown: markdown::markdown(&title, banner.as_deref(), &sections),
        figures: markdown::figure_files(&sections),
    }
}

/// The banner of a run that is not whole: interrupted, unfinished or one shard.
fn banner(input: &ReportInput) -> Option<String> {
    let s = input.summary;
    let mut why = Vec::new();
    if s.interrupted || input.phase != "complete" {
        why.push(format!(
            "this run is {} after {} of {} samples: the figures cover the samples done",
            if s.interrupted {
                "interrupted"
            } else {
                input.phase
            },
            s.samples_done,
            s.range.as_ref().map_or(s.samples, |r| r.end - r.start)
        ));
    }
    if let Some(r) = &s.range {
        why.push(format!(
            "this folder holds samples {}..{} of the study's {}, one part of it: merge the \
             shards (`dispersion merge`) for the study's verdict",
            r.start, r.end, r.of
        ));
    }
    (!why.is_empty()).then(|| format!("Partial run: {}.", why.join("; ")))
}

#[cfg(test)]
mod tests;
