//! Section 8, provenance: what ran, how, on what, and the study file verbatim: what a reviewer
//! needs to reproduce the run.

use super::ReportInput;
use super::doc::{Block, Cell, Section, Table, grouped};

pub fn section(input: &ReportInput) -> Section {
    let s = input.summary;
    let row = |k: &str, v: String| vec![Cell::text(k), Cell::text(v)];
    let stop = serde_json::to_value(s.stopping.reason)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default();
    let mut rows = vec![
        row(
            "tool",
            format!(
                "dispersion {} (build {})",
                s.tool_version, input.build_commit
            ),
        ),
        row("study", s.study.clone()),
        row("study hash", s.study_hash.clone()),
        row("model", s.model.clone()),
        row("seed", s.seed.to_string()),
        row("sampling contract", s.rng.clone()),
        row(
            "design",
            format!(
                "{}, {} replicate(s) of {} samples",
                s.design.design, s.design.replicates, s.design.samples_per_replicate
            ),
        ),
        row("backend", s.backend.clone()),
        row(
            "adapter",
            format!(
                "{} ({}, {}, {})",
                s.adapter.name, s.adapter.device_type, s.adapter.backend, s.adapter.driver
            ),
        ),
        vec![Cell::text("samples done"), Cell::count(s.samples_done)],
        row("why it stopped", stop),
        row("run folder", input.phase.to_string()),
    ];
    if let Some(r) = &s.range {
        rows.push(row(
            "samples of this folder",
            format!("{}..{} of {}", r.start, r.end, r.of),
        ));
    }
    if let Some(run) = &s.run {
        rows.push(row("command line", run.command_line.join(" ")));
        rows.push(row("started (UTC)", run.started_utc.clone()));
        rows.push(row("wall time", format!("{:.1} s", run.wall_time_s)));
    }
    let mut blocks = vec![Block::Table(Table {
        head: vec!["".into(), "".into()],
        rows,
    })];
    let rules: Vec<Vec<Cell>> = s
        .invalid_rules
        .iter()
        .map(|(rule, n)| vec![Cell::text(rule), Cell::count(*n), Cell::text("excluded")])
        .chain(s.unrealizable_rules.iter().map(|(rule, n)| {
            vec![
                Cell::text(rule),
                Cell::count(*n),
                Cell::text("flagged only (kept)"),
            ]
        }))
        .collect();
    blocks.push(Block::Para(format!(
        "{} valid and {} invalid samples; probabilities are conditional on a valid sample.",
        grouped(s.valid),
        grouped(s.invalid)
    )));
    if !rules.is_empty() {
        blocks.push(Block::Table(Table {
            head: vec!["input rule".into(), "samples".into(), "treatment".into()],
            rows: rules,
        }));
    }
    blocks.push(Block::Para(
        "The study as run, study.resolved.toml verbatim (the study hash is taken of the part of \
         it that decides the results):"
            .into(),
    ));
    blocks.push(Block::Verbatim("toml", input.study_toml.to_string()));
    Section {
        id: "provenance",
        title: "Provenance".into(),
        blocks,
    }
}
