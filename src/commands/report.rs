//! `dispersion report DIR`: the reliability report of a run folder, and the report a run or a
//! merge writes as it ends (report.html, report.md and report.md's figures).

use crate::cli::ReportArgs;
use crate::report::method_summary::MethodSummary;
use crate::report::reliability::{
    HistoryPoint, Kept, KeptLimit, Report, ReportInput, build, method,
};
use crate::report::summary::{RunRecord, Summary};
use crate::run::{RunSpec, RunState, summarize};
use crate::store::FIGURES_DIR;
use crate::store::merge::read_run;
use crate::store::output::write_atomic;
use crate::study::Study;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Rebuild the report of a run folder; returns the exit code.
pub fn report_command(args: &ReportArgs) -> anyhow::Result<i32> {
    let html = args
        .out
        .clone()
        .unwrap_or_else(|| args.dir.join("report.html"));
    let written = rebuild(&args.dir, &html)?;
    let mut stdout = std::io::stdout().lock();
    for p in written {
        writeln!(stdout, "wrote {}", p.display())?;
    }
    Ok(0)
}

/// The report of the run in `dir`, written to `html` (see [`write_report`]).
pub fn rebuild(dir: &Path, html: &Path) -> anyhow::Result<Vec<PathBuf>> {
    if let Some(summary) = method_summary(dir) {
        let toml = std::fs::read_to_string(dir.join("study.resolved.toml")).map_err(|e| {
            anyhow::anyhow!(
                "reading '{}': {e}",
                dir.join("study.resolved.toml").display()
            )
        })?;
        return write_method_report(html, &summary, &toml);
    }
    let run = read_run(dir)?;
    let phase = run.manifest.phase;
    let interrupted = phase != crate::store::manifest::Phase::Complete;
    let mut summary = summarize(&run.study, &run.spec, &run.state, &run.backend, interrupted);
    summary.run = recorded_run(dir);
    write_report(
        html,
        &Content {
            summary: &summary,
            study: &run.study,
            study_toml: &run.study_text,
            dir,
            spec: &run.spec,
            state: &run.state,
            phase: phase.name(),
        },
    )
}

/// The summary of a method run in `dir` (a summary.json with a `method`), if it holds one.
fn method_summary(dir: &Path) -> Option<MethodSummary> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// The run record (start, wall time, command line) the run wrote into its summary.json.
fn recorded_run(dir: &Path) -> Option<RunRecord> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some(RunRecord {
        started_utc: v.get("started_utc")?.as_str()?.to_string(),
        wall_time_s: v.get("wall_time_s")?.as_f64()?,
        command_line: v
            .get("command_line")?
            .as_array()?
            .iter()
            .filter_map(|a| a.as_str().map(String::from))
            .collect(),
    })
}

/// What a report is built from.
pub struct Content<'a> {
    pub summary: &'a Summary,
    pub study: &'a Study,
    pub study_toml: &'a str,
    /// The run folder.
    pub dir: &'a Path,
    pub spec: &'a RunSpec,
    pub state: &'a RunState,
    pub phase: &'a str,
}

/// Write the report to `html`, report.md beside it (same stem) and its figures into
/// [`FIGURES_DIR`] there, each file whole; the files written.
pub fn write_report(html: &Path, c: &Content) -> anyhow::Result<Vec<PathBuf>> {
    let history = history(c.state);
    let values: Vec<Vec<f32>> = c
        .state
        .values()
        .iter()
        .map(|v| v.values().collect())
        .collect();
    let boundaries: Vec<(String, String, f64)> = c
        .spec
        .limit_states
        .iter()
        .filter_map(|l| {
            let (col, at) = l.margin?.boundary()?;
            Some((l.id.into(), col.into(), at))
        })
        .collect();
    let kept = kept(c.spec, c.state);
    let report = build(&ReportInput {
        summary: c.summary,
        study_toml: c.study_toml,
        history: &history,
        values: &values,
        boundaries: &boundaries,
        kept: &kept,
        study: c.study,
        run_dir: &c.dir.display().to_string(),
        phase: c.phase,
        build_commit: BUILD_COMMIT,
    });
    write_files(html, &report)
}

/// Set by whoever builds (`DISPERSION_BUILD_COMMIT=$(git rev-parse HEAD) cargo build`): a build
/// script reading git would rebuild the crate at every commit.
const BUILD_COMMIT: &str = match option_env!("DISPERSION_BUILD_COMMIT") {
    Some(c) => c,
    None => "unknown",
};

/// The report of a method run (its summary and resolved study), written as [`write_report`]
/// writes one.
pub fn write_method_report(
    html: &Path,
    summary: &MethodSummary,
    study_toml: &str,
) -> anyhow::Result<Vec<PathBuf>> {
    write_files(html, &method::build(summary, study_toml, BUILD_COMMIT))
}

/// Write `report` to `html`, report.md beside it and its figures into [`FIGURES_DIR`] there.
fn write_files(html: &Path, report: &Report) -> anyhow::Result<Vec<PathBuf>> {
    let dir = html.parent().unwrap_or(Path::new("."));
    let figures = dir.join(FIGURES_DIR);
    std::fs::create_dir_all(&figures)
        .map_err(|e| anyhow::anyhow!("creating '{}': {e}", figures.display()))?;
    for (name, svg) in &report.figures {
        write_atomic(&figures.join(name), svg.as_bytes())?;
    }
    let md = html.with_extension("md");
    write_atomic(&md, report.markdown.as_bytes())?;
    write_atomic(html, report.html.as_bytes())?;
    Ok(vec![html.to_path_buf(), md])
}

/// The records `state` kept, with each limit state's failures and margin over them.
fn kept<'a>(spec: &'a RunSpec, state: &'a RunState) -> Kept<'a> {
    let r = state.records();
    let columns: Vec<(&str, &[f32])> = spec
        .columns
        .floats
        .iter()
        .map(|&(w, name)| (name, r.floats(w)))
        .collect();
    let flags = r.words.last().map_or(&[][..], Vec::as_slice);
    let value = |j: usize, name: &str| {
        columns
            .iter()
            .find(|c| c.0 == name)
            .map(|c| f64::from(c.1[j]))
    };
    let limits = spec
        .limit_states
        .iter()
        .map(|l| KeptLimit {
            failed: flags.iter().map(|&f| f & l.bit != 0).collect(),
            margin: l.margin.and_then(|m| {
                let v: Option<Vec<f64>> = (0..r.len()).map(|j| m.of(|n| value(j, n))).collect();
                Some((m.describe(), v?))
            }),
        })
        .collect();
    Kept {
        index: &r.index,
        columns,
        limits,
    }
}

/// The running counts after each block.
fn history(state: &RunState) -> Vec<HistoryPoint> {
    let mut at = HistoryPoint {
        samples: 0,
        valid: 0,
        failures: Vec::new(),
    };
    state
        .blocks()
        .iter()
        .map(|b| {
            at.samples += b.counts.n;
            at.valid += b.counts.valid;
            at.failures.resize(b.counts.limit.len(), 0);
            for (f, k) in at.failures.iter_mut().zip(&b.counts.limit) {
                *f += k;
            }
            at.clone()
        })
        .collect()
}
