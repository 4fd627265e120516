//! The statistics of one block of records on the host: its sub-blocks (the reduction's tiles)
//! are scanned in parallel (counts, column sums, and the values and records the run still has
//! room for) and combined in order, as the device combines them (`stats::reduce`).

use super::RunSpec;
use super::records::Records;
use super::state::Counts;
use crate::engine::ReducePlan;
use crate::engine::reduce::MAX_PREDICATES;
use crate::kernels::Kernel;
use crate::model::margin::MarginWords;
use crate::stats::Moments;
use crate::stats::reduce::{self, COLUMN_WORDS, ColumnSums};

/// Where a statistics column's values come from: a record word, or a limit state's margin
/// computed from the record.
#[derive(Debug, Clone, Copy)]
pub enum Source {
    Word(usize),
    Margin(MarginWords),
}

/// Samples per statistics sub-block: the reduction's tile. Sub-blocks are scanned in parallel
/// and combined in index order, so the results depend on this fixed split only, never on the
/// threads.
const SUB_BLOCK: usize = reduce::TILE;

/// The counts of one sub-block (a tile), the sums of each statistics column, its valid values
/// per column (only while the quantile store has room) and its valid records (only while the
/// kept records have room).
struct Part {
    counts: Counts,
    sums: Vec<ColumnSums>,
    xs: Vec<Vec<f32>>,
    records: Option<Records>,
}

/// What a block's scan keeps beside its counts.
#[derive(Debug, Clone, Copy)]
pub(super) struct Keep {
    /// Each statistics column's valid values.
    pub values: bool,
    /// The valid samples' records, given the global index of the block's first sample.
    pub records_from: Option<u64>,
}

/// [`scan`] as a task compiled for the CPU's vector width (the counting and sum loops
/// vectorize).
struct Scan<'a> {
    spec: &'a RunSpec,
    tests: &'a [(u32, u32)],
    start: u64,
    base: u32,
    cols: &'a [u32],
    words: usize,
    stat_cols: &'a [(Source, String)],
    keep: Keep,
}

impl crate::lanes::SimdTask for Scan<'_> {
    type Output = Part;
    #[inline(always)]
    fn run<const BLOCK: usize, const SET: usize>(self) -> Part {
        scan(
            (self.spec, self.tests),
            (self.start, self.base),
            self.cols,
            self.words,
            self.stat_cols,
            self.keep,
        )
    }
}

/// Counts and column sums of one sub-block, from its records in columns (`cols[w * n + j]` is
/// word `w` of sample `start + j`, at position `base + j` of its block); `keep` says what it also
/// returns. Each count is its own pass over the flag words, one per test of [`predicates`].
#[inline(always)]
fn scan(
    (spec, tests): (&RunSpec, &[(u32, u32)]),
    (start, base): (u64, u32),
    cols: &[u32],
    words: usize,
    stat_cols: &[(Source, String)],
    keep: Keep,
) -> Part {
    let n = cols.len() / words;
    let flags = &cols[(words - 1) * n..];
    let counted: Vec<u64> = tests
        .iter()
        .map(|&(all, none)| count_where(flags, |f| f & all == all && f & none == 0))
        .collect();
    let counts = counts_of(spec, n as u64, &counted);
    let n_valid = counts.valid as usize;
    let invalid = tests[0].1;
    let valid = |f: u32| f & invalid == 0;
    let mut p = Part {
        counts,
        sums: Vec::with_capacity(stat_cols.len()),
        xs: Vec::new(),
        records: None,
    };
    // Positions of the valid samples, when some are not: the kept values and records are
    // gathered from them.
    let all_valid = n_valid == n;
    let at: Vec<usize> = if all_valid {
        Vec::new()
    } else {
        (0..n).filter(|&j| valid(flags[j])).collect()
    };
    let index_of = |j: usize| start + (if all_valid { j } else { at[j] }) as u64;
    let is_valid: Vec<bool> = flags.iter().map(|&f| valid(f)).collect();
    let mut margin: Vec<f32> = Vec::new();
    for (source, _) in stat_cols {
        let column: &[f32] = match source {
            Source::Word(w) => bytemuck::cast_slice(&cols[w * n..(w + 1) * n]),
            Source::Margin(m) => {
                margin.clear();
                margin.extend((0..n).map(|j| m.at(|w| f32::from_bits(cols[w * n + j]))));
                &margin
            }
        };
        p.sums.push(reduce::tile(column, &is_valid, base));
        if keep.values {
            p.xs.push(if all_valid {
                column.to_vec()
            } else {
                at.iter().map(|&j| column[j]).collect()
            });
        }
    }
    if let Some(from) = keep.records_from {
        let pick = |w: usize| -> Vec<u32> {
            let column = &cols[w * n..(w + 1) * n];
            if all_valid {
                column.to_vec()
            } else {
                at.iter().map(|&j| column[j]).collect()
            }
        };
        p.records = Some(Records {
            index: (0..n_valid).map(|j| index_of(j) - start + from).collect(),
            words: (0..words).map(pick).collect(),
        });
    }
    p
}

/// The flag tests a block's counts are made of, in [`counts_of`]'s order: a flag word `f`
/// passes `(all, none)` when `f & all == all` and `f & none == 0`. The first is validity (no
/// invalid-input rule's bit), the last the absence of every flag-only rule's bit.
pub(super) fn predicates(spec: &RunSpec) -> Vec<(u32, u32)> {
    let invalid = rule_mask(spec.invalid_rules.len()) << spec.invalid_shift;
    let flagged = rule_mask(spec.flagged_rules.len()) << spec.flagged_shift;
    let of_valid = |bit: u32| {
        assert_eq!(bit.count_ones(), 1, "a counted property is one flag bit");
        (bit, invalid)
    };
    let rule = |shift: u32, r: usize| (1u32 << (shift + r as u32), 0);
    let mut p = vec![(0, invalid)];
    p.extend(spec.limit_states.iter().map(|l| of_valid(l.bit)));
    for l in &spec.limit_states {
        p.extend((0..l.parts.len()).map(|i| {
            let (all, none) = l.part_masks(i);
            (all, none | invalid)
        }));
    }
    p.extend(spec.counters.iter().map(|c| of_valid(c.1)));
    p.extend((0..spec.invalid_rules.len()).map(|r| rule(spec.invalid_shift, r)));
    p.extend((0..spec.flagged_rules.len()).map(|r| rule(spec.flagged_shift, r)));
    p.push((0, flagged));
    p
}

/// The counts of `n` samples from how many passed each of [`predicates`] (no moments yet).
pub(super) fn counts_of(spec: &RunSpec, n: u64, counted: &[u64]) -> Counts {
    let mut c = counted.iter().copied();
    let mut take = |k: usize| -> Vec<u64> { c.by_ref().take(k).collect() };
    let valid = take(1)[0];
    let limit = take(spec.limit_states.len());
    let parts = take(spec.limit_states.iter().map(|l| l.parts.len()).sum());
    let counters = take(spec.counters.len());
    let invalid = take(spec.invalid_rules.len());
    let flagged = take(spec.flagged_rules.len());
    let unflagged = take(1)[0];
    Counts {
        n,
        valid,
        limit,
        parts,
        counters,
        invalid,
        flagged,
        flagged_any: n - unflagged,
        moments: Vec::new(),
    }
}

/// What a device reduces of `spec`'s records with these statistics columns (`None` where the
/// model counts more than the device holds).
pub(super) fn reduce_plan(spec: &RunSpec, stat_cols: &[(Source, String)]) -> Option<ReducePlan> {
    let columns = stat_cols
        .iter()
        .map(|(s, _)| match s {
            Source::Word(w) => [0, *w as u32, 0, 0, 0, 0, 0, 0],
            Source::Margin(m) => m.descriptor(),
        })
        .collect();
    let predicates = predicates(spec);
    (predicates.len() <= MAX_PREDICATES).then(|| ReducePlan {
        invalid: predicates[0].1,
        columns,
        predicates,
    })
}

/// The counts of the block of `count` samples from `start` from the words a device reduction by
/// `plan` gave it: the same bits as [`accumulate`] on the host.
pub(super) fn from_device(
    spec: &RunSpec,
    plan: &ReducePlan,
    (start, count): (u64, u64),
    words: &[u32],
) -> Counts {
    let k = plan.predicates.len();
    let counted: Vec<u64> = words[..k].iter().map(|&c| u64::from(c)).collect();
    let mut counts = counts_of(spec, count, &counted);
    counts.moments = words[k..]
        .chunks(COLUMN_WORDS)
        .map(|w| Moments::from_sums(&ColumnSums::from_words(w), start))
        .collect();
    counts
}

fn rule_mask(n: usize) -> u32 {
    if n >= 32 { u32::MAX } else { (1u32 << n) - 1 }
}

/// How many flag words satisfy `pred` (a loop that vectorizes).
#[inline(always)]
fn count_where(flags: &[u32], pred: impl Fn(u32) -> bool) -> u64 {
    flags.iter().filter(|&&f| pred(f)).count() as u64
}

/// The counts of the block of records from `start` and, as `keep` asks, per sub-block each
/// column's valid values, and the block's valid records. With `fused`, each sub-block is first computed by that kernel in the
/// same task, in columns, and written to `recs` only when `records` (a sink needs them);
/// otherwise `recs` holds the records. The block's counts are the fold of its sub-blocks in
/// order, from zero.
pub(super) fn accumulate(
    spec: &RunSpec,
    start: u64,
    recs: &mut [u32],
    (fused, records): (Option<&dyn Kernel>, bool),
    stat_cols: &[(Source, String)],
    (zeros, keep): (Counts, Keep),
) -> (Counts, Vec<Vec<Vec<f32>>>, Option<Records>) {
    use crate::lanes::{Scratch, columns_to_records, records_to_columns, simd};
    use rayon::prelude::*;
    let words = spec.eval.record_words();
    let tests = predicates(spec);
    let parts: Vec<Part> = recs
        .par_chunks_mut(SUB_BLOCK * words)
        .enumerate()
        .map(|(c, r)| {
            let first = start + (c * SUB_BLOCK) as u64;
            let keep = Keep {
                records_from: keep.records_from.map(|g| g + (c * SUB_BLOCK) as u64),
                ..keep
            };
            let mut cols = Scratch::take(r.len());
            match fused {
                Some(k) => {
                    k.eval_cpu_columns(first, &mut cols);
                    spec.eval.finish_columns(&mut cols);
                    if records {
                        columns_to_records(&cols, words, r);
                    }
                }
                None => records_to_columns(r, words, &mut cols),
            }
            simd(Scan {
                spec,
                tests: &tests,
                start: first,
                base: (c * SUB_BLOCK) as u32,
                cols: &cols,
                words,
                stat_cols,
                keep,
            })
        })
        .collect();
    let mut block = zeros;
    let mut values = Vec::with_capacity(parts.len());
    let mut records = keep.records_from.map(|_| Records::empty(words));
    block.moments = (0..stat_cols.len())
        .map(|c| {
            let tiles: Vec<ColumnSums> = parts.iter().map(|p| p.sums[c]).collect();
            Moments::from_sums(&reduce::combine(&tiles), start)
        })
        .collect();
    for p in parts {
        block.merge(&p.counts);
        values.push(p.xs);
        if let (Some(all), Some(r)) = (&mut records, &p.records) {
            all.extend_from(r, r.len());
        }
    }
    (block, values, records)
}
