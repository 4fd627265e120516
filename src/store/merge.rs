//! Shards of one study into the run one process over the whole study would have made: their
//! blocks are folded in index order from zero, as the run folds them, so summary.json and
//! samples.csv come out byte-identical to that run's (but for the fields that record time),
//! whatever order the shards are named in. A `[stopping]` rule is applied here, after each
//! block, as the whole run applies it.

use super::checkpoint::{self, STATE_FILE, Saved, VALUES_FILE};
use super::manifest::{Identity, MANIFEST_FILE, Manifest, Phase};
use crate::error::{InputError, InputProblem};
use crate::methods::importance::ImportanceSums;
use crate::report::method_summary::MethodSummary;
use crate::report::summary::StopReason;
use crate::run::{BackendInfo, Plan, RunSpec, RunState, new_state, target_reached};
use crate::study::{Overrides, Study, parse};
use std::io::{BufRead, Write};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// One shard's folder, read.
pub struct Shard {
    pub dir: PathBuf,
    pub manifest: Manifest,
}

/// A problem with the shards: bad input (exit code 2) naming the folder.
fn bad(dir: &Path, allowed: impl Into<String>) -> anyhow::Error {
    InputError::one("merge", InputProblem::new("shard", dir.display(), allowed)).into()
}

/// Read each folder's run.json; they must be of one study.
pub fn read_shards(dirs: &[PathBuf]) -> anyhow::Result<Vec<Shard>> {
    let mut shards: Vec<Shard> = Vec::new();
    for dir in dirs {
        let text = std::fs::read_to_string(dir.join(MANIFEST_FILE)).map_err(|e| {
            bad(
                dir,
                format!("has no readable {MANIFEST_FILE} ({e}): not a run folder"),
            )
        })?;
        let manifest = Manifest::parse(&text).ok_or_else(|| {
            bad(
                dir,
                format!("its {MANIFEST_FILE} is not a dispersion run manifest"),
            )
        })?;
        if let Some(first) = shards.first()
            && !first.manifest.identity.same_study(&manifest.identity)
        {
            return Err(bad(
                dir,
                format!(
                    "holds {}, not a shard of {} (in '{}'): shards must share the study, seed, \
                     sampling contract, tool version and samples_csv",
                    manifest.identity.describe(),
                    first.manifest.identity.describe(),
                    first.dir.display()
                ),
            ));
        }
        shards.push(Shard {
            dir: dir.clone(),
            manifest,
        });
    }
    shards.sort_by_key(|s| s.manifest.identity.blocks);
    for pair in shards.windows(2) {
        let (a, b) = (&pair[0].manifest.identity, &pair[1].manifest.identity);
        if b.blocks[0] < a.blocks[1] {
            return Err(bad(
                &pair[1].dir,
                format!(
                    "covers samples {}..{}, which overlap {}..{} of '{}'",
                    b.range[0],
                    b.range[1],
                    a.range[0],
                    a.range[1],
                    pair[0].dir.display()
                ),
            ));
        }
    }
    Ok(shards)
}

/// The study the shards ran (from the first one's study.resolved.toml, checked against its
/// hash).
pub fn shards_study(shards: &[Shard]) -> anyhow::Result<(Study, String)> {
    let first = shards
        .first()
        .ok_or_else(|| anyhow::anyhow!("no shards to merge"))?;
    let path = first.dir.join("study.resolved.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        bad(
            &first.dir,
            format!("has no readable study.resolved.toml ({e})"),
        )
    })?;
    let study = parse(&text, &path.display().to_string(), &Overrides::default())?;
    let hash = crate::report::summary::fnv1a_hex(study.results_toml().as_bytes());
    if hash != first.manifest.identity.study_hash {
        return Err(bad(
            &first.dir,
            format!("its study.resolved.toml (hash {hash}) is not the study its run.json names"),
        ));
    }
    Ok((study, text))
}

/// One run folder, read whole: its manifest, study and saved state.
pub struct SavedRun {
    pub manifest: Manifest,
    pub study: Study,
    /// study.resolved.toml, verbatim.
    pub study_text: String,
    pub spec: RunSpec,
    pub state: RunState,
    pub backend: BackendInfo,
}

/// Read the run in `dir` (finished, interrupted, killed or merged) as its last checkpoint
/// left it.
pub fn read_run(dir: &Path) -> anyhow::Result<SavedRun> {
    let mut shards = read_shards(&[dir.to_path_buf()])?;
    let (study, study_text) = shards_study(&shards)?;
    let spec = crate::run::spec_of(&study)?;
    let shard = shards.remove(0);
    let Saved { state, backend, .. } = saved(&study, &spec, &shard)?;
    Ok(SavedRun {
        manifest: shard.manifest,
        study,
        study_text,
        spec,
        state,
        backend,
    })
}

/// The last checkpoint of `shard`'s folder (state.bin and values.bin).
fn saved(study: &Study, spec: &RunSpec, shard: &Shard) -> anyhow::Result<Saved> {
    let read = |name: &str| {
        std::fs::read(shard.dir.join(name))
            .map_err(|e| bad(&shard.dir, format!("has no readable {name} ({e})")))
    };
    let (bytes, values) = (read(STATE_FILE)?, read(VALUES_FILE)?);
    let fresh = new_state(study, spec, shard.manifest.identity.block_range());
    checkpoint::decode(&bytes, &values, fresh)
        .map_err(|why| bad(&shard.dir, format!("its {STATE_FILE} {why}")))
}

/// The blocks of `[0, blocks)` that `shards` leave out, as sample ranges of `plan`.
pub fn missing(plan: &Plan, covered: &[Range<u64>]) -> Vec<Range<u64>> {
    let mut gaps = Vec::new();
    let mut at = 0;
    for r in covered {
        if r.start > at {
            gaps.push(plan.samples_of(&(at..r.start)));
        }
        at = at.max(r.end);
    }
    if at < plan.blocks() {
        gaps.push(plan.samples_of(&(at..plan.blocks())));
    }
    gaps
}

/// The merged run.
pub struct Merged {
    pub state: RunState,
    pub backend: BackendInfo,
    /// Rows of samples.csv to take from each shard, in order.
    pub rows: Vec<u64>,
}

/// Fold the shards' saved states in block order into the state of the whole study.
pub fn fold(study: &Study, spec: &RunSpec, shards: &[Shard]) -> anyhow::Result<Merged> {
    let plan = Plan::of(study, spec);
    let mut merged = new_state(study, spec, 0..plan.blocks());
    let mut backends: Vec<BackendInfo> = Vec::new();
    let mut rows = Vec::new();
    let mut gaps: Vec<String> = Vec::new();
    'shards: for shard in shards {
        let blocks = shard.manifest.identity.block_range();
        let Saved { state, backend, .. } = saved(study, spec, shard)?;
        if !backends.contains(&backend) {
            backends.push(backend);
        }
        let mut taken = 0;
        if merged.next_block() < blocks.start {
            // Blocks before this shard are missing; the rule may still stop before them.
            break 'shards;
        }
        let values: Vec<Vec<f32>> = state
            .values()
            .iter()
            .map(|v| v.values().collect())
            .collect();
        let (mut offset, mut record) = (0usize, 0usize);
        for b in state.blocks() {
            let (kept, records) = (b.kept as usize, b.records as usize);
            let part = values
                .iter()
                .map(|v| v[offset..offset + kept].to_vec())
                .collect();
            offset += kept;
            let block_records = state.records().slice(record, records);
            record += records;
            merged.push(b.counts.clone(), vec![part], Some(&block_records));
            if plan.block(b.block).replicate == 0 {
                taken += b.counts.n;
            }
            if target_reached(study, spec, &merged) {
                merged.stopped = Some(StopReason::TargetReached);
                rows.push(taken);
                break 'shards;
            }
        }
        rows.push(taken);
        if state.next_block() < blocks.end {
            gaps.push(format!(
                "'{}' has {} of its {} samples (resume it)",
                shard.dir.display(),
                state.samples_done(),
                shard.manifest.identity.range[1] - shard.manifest.identity.range[0]
            ));
            break 'shards;
        }
    }
    if merged.stopped.is_none() {
        if merged.next_block() == plan.blocks() {
            merged.stopped = Some(StopReason::SampleCeiling);
        } else {
            let shards_ranges: Vec<Range<u64>> = shards
                .iter()
                .map(|s| s.manifest.identity.block_range())
                .collect();
            for g in missing(&plan, &shards_ranges) {
                gaps.push(format!("samples {}..{} are in no shard", g.start, g.end));
            }
            let dir = shards.first().map_or(PathBuf::new(), |s| s.dir.clone());
            return Err(bad(
                &dir,
                format!(
                    "the shards do not cover the study's {} samples: {}",
                    plan.sample_at(plan.blocks()),
                    gaps.join("; ")
                ),
            ));
        }
    }
    Ok(Merged {
        state: merged,
        backend: joined(&backends),
        rows,
    })
}

/// One backend for the summary: the shards', or each kind and adapter joined.
fn joined(backends: &[BackendInfo]) -> BackendInfo {
    let mut out = backends.first().cloned().expect("at least one shard");
    if backends.len() > 1 {
        let join = |f: fn(&BackendInfo) -> &str| {
            let mut seen: Vec<&str> = Vec::new();
            for b in backends {
                if !seen.contains(&f(b)) {
                    seen.push(f(b));
                }
            }
            seen.join(" + ")
        };
        out.kind = join(|b| &b.kind);
        out.adapter.name = join(|b| &b.adapter.name);
    }
    out
}

/// samples.csv of the merged run: the first shard's header, then each shard's first `rows`
/// rows, in order, into `out`; returns the bytes written.
pub fn concat_csv(shards: &[Shard], rows: &[u64], out: &mut impl Write) -> anyhow::Result<u64> {
    let mut header: Option<String> = None;
    let mut written = 0u64;
    for (shard, &want) in shards.iter().zip(rows) {
        let path = shard.dir.join("samples.csv");
        let file = std::fs::File::open(&path)
            .map_err(|e| bad(&shard.dir, format!("has no readable samples.csv ({e})")))?;
        let mut r = std::io::BufReader::with_capacity(1 << 20, file);
        let mut line = String::new();
        r.read_line(&mut line)?;
        match &header {
            None => {
                out.write_all(line.as_bytes())?;
                written += line.len() as u64;
                header = Some(line.clone());
            }
            Some(h) if *h == line => {}
            Some(_) => return Err(bad(&shard.dir, "its samples.csv has another header")),
        }
        let mut buf = Vec::new();
        for _ in 0..want {
            buf.clear();
            if r.read_until(b'\n', &mut buf)? == 0 {
                return Err(bad(
                    &shard.dir,
                    format!("its samples.csv has fewer than {want} rows"),
                ));
            }
            out.write_all(&buf)?;
            written += buf.len() as u64;
        }
    }
    Ok(written)
}

/// The identity of the merged run.
pub fn merged_identity(study: &Study, spec: &RunSpec) -> Identity {
    let plan = Plan::of(study, spec);
    Identity::of(study, &plan, &(0..plan.blocks()))
}

/// The summary of importance sampling over the shards' batches, each shard's own summary
/// read from its folder: the batches' sums folded in order, so the bits of one whole run.
/// Every batch must be in a complete shard, and the shards must share their center.
pub fn fold_importance(
    study: &Study,
    spec: &RunSpec,
    shards: &[Shard],
) -> anyhow::Result<MethodSummary> {
    let plan = Plan::of(study, spec);
    let ranges: Vec<Range<u64>> = shards
        .iter()
        .map(|s| s.manifest.identity.block_range())
        .collect();
    let gaps: Vec<String> = missing(&plan, &ranges)
        .iter()
        .map(|g| format!("{}..{}", g.start, g.end))
        .collect();
    if !gaps.is_empty() {
        return Err(InputError::one(
            "merge",
            InputProblem::new(
                "shards",
                format!("samples {} in no folder", gaps.join(", ")),
                "importance sampling merges every batch of the study: run the missing shards",
            ),
        )
        .into());
    }
    let mut merged: Option<MethodSummary> = None;
    let mut batches = Vec::new();
    let mut evaluations = 0;
    for shard in shards {
        if shard.manifest.phase != Phase::Complete {
            return Err(bad(
                &shard.dir,
                "is not complete: `dispersion run ... --resume` finishes it first",
            ));
        }
        let path = shard.dir.join("summary.json");
        let summary: MethodSummary = std::fs::read_to_string(&path)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .ok_or_else(|| bad(&shard.dir, "has no readable summary.json of a method run"))?;
        let Some(is) = &summary.importance else {
            return Err(bad(
                &shard.dir,
                "its summary.json holds no importance sampling",
            ));
        };
        let expected = shard.manifest.identity.block_range();
        let whole = expected == (0..plan.blocks());
        let parts = if whole {
            vec![is.sums]
        } else {
            is.batches.clone()
        };
        if parts.len() as u64 != expected.end - expected.start {
            return Err(bad(
                &shard.dir,
                format!(
                    "its summary.json holds {} batches, not the {} of its range",
                    parts.len(),
                    expected.end - expected.start
                ),
            ));
        }
        evaluations += is.sums.samples;
        batches.extend(parts);
        match &merged {
            None => merged = Some(summary),
            Some(first) => {
                let c = first.importance.as_ref().map(|i| &i.center);
                if c != Some(&is.center) {
                    return Err(bad(
                        &shard.dir,
                        format!(
                            "samples around the center {:?}, not {:?} as the first shard: shards must share the design point",
                            is.center,
                            c.cloned().unwrap_or_default()
                        ),
                    ));
                }
                if first.backend != summary.backend {
                    eprintln!(
                        "note: shard '{}' ran on the {}, the first on the {}: both give the same bits",
                        shard.dir.display(),
                        summary.backend,
                        first.backend
                    );
                }
            }
        }
    }
    let mut summary = merged.ok_or_else(|| anyhow::anyhow!("no shards to merge"))?;
    let sums = ImportanceSums::fold(&batches);
    if let Some(is) = summary.importance.as_mut() {
        is.sums = sums;
        is.estimate = sums.estimate();
        is.batches = Vec::new();
    }
    summary.evaluations = summary.form.as_ref().map_or(0, |f| f.result.evaluations) + evaluations;
    Ok(summary)
}
