//! Section 6, worst and boundary cases: per limit state, the kept samples nearest its boundary
//! (smallest |margin|) and the most extreme (smallest margin: deepest in failure), with their
//! inputs and the commands that reproduce each.

use super::ReportInput;
use super::doc::{Block, Cell, Section, Table, grouped, sci};
use crate::study::ModelKind;

/// Samples listed per kind.
const LISTED: usize = 10;

pub fn section(input: &ReportInput) -> Section {
    let kept = input.kept;
    let mut blocks = vec![Block::Para(format!(
        "Per limit state, the {LISTED} samples nearest its boundary and the {LISTED} most \
         extreme (smallest margin: deepest in failure, or nearest to it where none fails), \
         among the first {} valid samples the run kept. `dispersion sample` recomputes a sample \
         from the study and its seed and prints its samples.csv row; for a dual-spin sample, \
         the `dispersion simulate dualspin` line shows its coning trajectory.",
        grouped(kept.index.len() as u64)
    ))];
    for (l, k) in input.summary.limit_states.iter().zip(&kept.limits) {
        let Some((formula, margin)) = &k.margin else {
            continue;
        };
        let mut order: Vec<usize> = (0..margin.len()).filter(|&j| !margin[j].is_nan()).collect();
        let mut nearest = order.clone();
        nearest.sort_by(|&a, &b| margin[a].abs().total_cmp(&margin[b].abs()));
        nearest.truncate(LISTED);
        order.sort_by(|&a, &b| margin[a].total_cmp(&margin[b]));
        order.truncate(LISTED);
        for (kind, picked) in [("nearest the boundary", &nearest), ("most extreme", &order)] {
            blocks.push(Block::Para(format!(
                "{}: the {} samples {kind} (margin {formula}).",
                l.id,
                picked.len()
            )));
            blocks.push(Block::Table(table(input, picked, margin, &k.failed)));
            blocks.push(Block::Verbatim("sh", commands(input, picked, margin)));
        }
    }
    Section {
        id: "cases",
        title: "Worst and boundary cases".into(),
        blocks,
    }
}

fn table(input: &ReportInput, picked: &[usize], margin: &[f64], failed: &[bool]) -> Table {
    let kept = input.kept;
    let dispersed = kept.dispersed(input.study);
    let mut head: Vec<String> = ["sample", "margin", "fails"].map(String::from).to_vec();
    head.extend(dispersed.iter().map(|(i, _)| i.name.to_string()));
    let rows = picked
        .iter()
        .map(|&j| {
            let mut row = vec![
                // An identifier, not a quantity: its digits as the commands print them.
                Cell {
                    text: kept.index[j].to_string(),
                    value: Some(kept.index[j] as f64),
                },
                Cell::num(margin[j], 4),
                Cell::text(if failed[j] { "yes" } else { "no" }),
            ];
            row.extend(dispersed.iter().map(|(_, v)| Cell::num(f64::from(v[j]), 5)));
            row
        })
        .collect();
    Table { head, rows }
}

/// The lines that reproduce each picked sample.
fn commands(input: &ReportInput, picked: &[usize], margin: &[f64]) -> String {
    let kept = input.kept;
    let samples = input.summary.samples;
    let dualspin = input.study.model() != ModelKind::Penetration;
    let mut out = String::new();
    for &j in picked {
        let i = kept.index[j];
        if i >= samples {
            out.push_str(&format!(
                "# sample {} of replicate {}: `dispersion sample` reprints replicate 0's only\n",
                i % samples,
                i / samples
            ));
            continue;
        }
        out.push_str(&format!(
            "# sample {i}, margin {}\ndispersion sample {} --index {i}\n",
            sci(margin[j], 4),
            shell_word(input.run_dir)
        ));
        if dualspin {
            let line = crate::report::simulate_line(|name| kept.column(name).map(|v| v[j]));
            out.push_str(&format!("{line}\n"));
        }
    }
    out
}

/// `s` as one shell word: single-quoted unless it is plain.
fn shell_word(s: &str) -> String {
    let plain = |c: char| c.is_ascii_alphanumeric() || "/._-+:@".contains(c);
    if !s.is_empty() && s.chars().all(plain) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}
