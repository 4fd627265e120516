//! `dispersion merge`: shard folders into the run folder of the whole study, and
//! `dispersion status`: how far each folder got and what no folder covers.

use crate::cli::{MergeArgs, StatusArgs};
use crate::error::{InputError, InputProblem};
use crate::report::summary::RunClock;
use crate::run::{Plan, RunSpec, new_state, spec_of, summarize};
use crate::store::lock::held_by;
use crate::store::manifest::{Manifest, Phase};
use crate::store::merge::{
    Shard, concat_csv, fold, fold_importance, merged_identity, missing, read_shards, shards_study,
};
use crate::store::output::PendingOutput;
use crate::store::{Mode, RunStore};
use crate::study::{Method, Study};
use std::io::Write;

/// Merge the shards; returns the exit code.
pub fn merge_command(args: &MergeArgs) -> anyhow::Result<i32> {
    let clock = RunClock::start();
    let out_dir = std::fs::canonicalize(&args.out).ok();
    for d in &args.dirs {
        if out_dir.is_some() && std::fs::canonicalize(d).ok() == out_dir {
            return Err(InputError::one(
                "command line",
                InputProblem::new("--out", args.out.display(), "must not be one of the shards"),
            )
            .into());
        }
    }
    let shards = read_shards(&args.dirs)?;
    let (study, resolved) = shards_study(&shards)?;
    let spec = spec_of(&study)?;
    if study.method().method != Method::Mc {
        return merge_method(args, &study, &spec, &shards, &resolved);
    }
    let merged = fold(&study, &spec, &shards)?;
    let plan = Plan::of(&study, &spec);
    let manifest = Manifest::new(&study, merged_identity(&study, &spec), None);
    let mode = if args.force { Mode::Force } else { Mode::Fresh };
    let fresh = new_state(&study, &spec, 0..plan.blocks());
    let (mut store, _, notes) = RunStore::open(&args.out, manifest, mode, fresh)?;
    for n in notes {
        eprintln!("note: {n}");
    }
    store.write("study.resolved.toml", resolved.as_bytes())?;
    // As a run ends: the state, then samples.csv, the summary and run.json.
    let csv = if study.samples_csv() {
        let mut out = PendingOutput::create(Some(&store.dir().join("samples.csv")))?;
        let bytes = concat_csv(&shards, &merged.rows, &mut out)?;
        Some((out, bytes))
    } else {
        None
    };
    let csv_bytes = csv.as_ref().map_or(0, |c| c.1);
    store.write_values(&merged.state)?;
    store.save(&merged.state, &merged.backend, csv_bytes, false)?;
    if let Some((out, _)) = csv {
        out.commit()?;
    }
    let mut summary = summarize(&study, &spec, &merged.state, &merged.backend, false);
    summary.run = Some(clock.record());
    store.write("summary.json", summary.to_json().as_bytes())?;
    super::report::write_report(
        &store.dir().join("report.html"),
        &super::report::Content {
            summary: &summary,
            study: &study,
            study_toml: &resolved,
            dir: store.dir(),
            spec: &spec,
            state: &merged.state,
            phase: Phase::Complete.name(),
        },
    )?;
    store.mark(Phase::Complete, &merged.state)?;
    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "merged {} shards ({} samples)",
        shards.len(),
        merged.state.samples_done()
    )?;
    write!(stdout, "{}", summary.human())?;
    writeln!(stdout, "  outputs in {}", store.dir().display())?;
    Ok(0)
}

/// Merge the shards of importance sampling (the one method that shards): their batches'
/// sums folded in order into the summary.json of the whole run, and its report.
fn merge_method(
    args: &MergeArgs,
    study: &Study,
    spec: &RunSpec,
    shards: &[Shard],
    resolved: &str,
) -> anyhow::Result<i32> {
    let summary = fold_importance(study, spec, shards)?;
    let plan = Plan::of(study, spec);
    let manifest = Manifest::new(study, merged_identity(study, spec), None);
    let mode = if args.force { Mode::Force } else { Mode::Fresh };
    let state = new_state(study, spec, 0..plan.blocks());
    let (mut store, _, notes) = RunStore::open(&args.out, manifest, mode, state)?;
    for n in notes {
        eprintln!("note: {n}");
    }
    store.write("study.resolved.toml", resolved.as_bytes())?;
    store.write("summary.json", summary.to_json().as_bytes())?;
    super::report::write_method_report(&store.dir().join("report.html"), &summary, resolved)?;
    store.mark_at(Phase::Complete, plan.sample_at(plan.blocks()), None)?;
    let mut stdout = std::io::stdout().lock();
    writeln!(stdout, "merged {} shards", shards.len())?;
    write!(stdout, "{}", summary.human())?;
    writeln!(stdout, "  outputs in {}", store.dir().display())?;
    Ok(0)
}

/// Print each folder's progress and, for shards of one study, the samples none covers.
pub fn status_command(args: &StatusArgs) -> anyhow::Result<i32> {
    let mut stdout = std::io::stdout().lock();
    let mut read = Vec::new();
    for dir in &args.dirs {
        let manifest = std::fs::read_to_string(dir.join(crate::store::manifest::MANIFEST_FILE))
            .ok()
            .and_then(|t| Manifest::parse(&t));
        let Some(m) = manifest else {
            writeln!(stdout, "{}: no run (no readable run.json)", dir.display())?;
            continue;
        };
        let id = &m.identity;
        let size = id.range[1] - id.range[0];
        let phase = match (m.phase, held_by(dir)) {
            (_, Some(who)) => format!("running ({who})"),
            (Phase::Running, None) => {
                "stopped without ending (killed?): `--resume` continues".into()
            }
            (Phase::Interrupted | Phase::Failed, None) => {
                format!("{}: `--resume` continues", m.phase.name())
            }
            (Phase::Complete, None) => "complete".into(),
        };
        let done = if m.phase == Phase::Complete {
            m.samples_done
        } else {
            m.checkpoint_samples
        };
        writeln!(
            stdout,
            "{}: {}{}, samples {}..{}: {done} of {size} ({:.1}%) {}, updated {}",
            dir.display(),
            m.study,
            m.shard
                .as_deref()
                .map(|s| format!(" shard {s}"))
                .unwrap_or_default(),
            id.range[0],
            id.range[1],
            100.0 * done as f64 / size.max(1) as f64,
            if m.phase == Phase::Complete {
                "done"
            } else {
                "at the last checkpoint"
            },
            m.updated_utc
        )?;
        writeln!(stdout, "  {phase}")?;
        read.push(m);
    }
    if let Some(first) = read.first()
        && read.iter().all(|m| first.identity.same_study(&m.identity))
    {
        let plan = first.identity.plan();
        let mut ranges: Vec<_> = read.iter().map(|m| m.identity.block_range()).collect();
        ranges.sort_by_key(|r| r.start);
        let gaps = missing(&plan, &ranges);
        let total = plan.sample_at(plan.blocks());
        if gaps.is_empty() {
            writeln!(stdout, "every sample of the study's {total} is in a folder")?;
        } else {
            let list: Vec<String> = gaps
                .iter()
                .map(|g| format!("{}..{}", g.start, g.end))
                .collect();
            writeln!(
                stdout,
                "in no folder: samples {} (of {total})",
                list.join(", ")
            )?;
        }
    }
    Ok(0)
}
