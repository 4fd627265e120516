//! The statistics of one block of records: its sub-blocks are scanned in parallel (counts,
//! moments, and the values and records the run still has room for) and folded in order.

use super::RunSpec;
use super::records::Records;
use super::state::Counts;
use crate::kernels::Kernel;
use crate::model::margin::MarginWords;
use crate::stats::Moments;

/// Where a statistics column's values come from: a record word, or a limit state's margin
/// computed from the record.
#[derive(Debug, Clone, Copy)]
pub enum Source {
    Word(usize),
    Margin(MarginWords),
}

/// Samples per statistics sub-block: sub-blocks are scanned in parallel and merged in index
/// order, so the results depend on this fixed split only, never on the threads.
const SUB_BLOCK: usize = 2048;

/// The counts and moments of one sub-block, its valid values per column (only while the
/// quantile store has room) and its valid records (only while the kept records have room).
struct Part {
    counts: Counts,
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

/// [`scan`] as a task compiled for the CPU's vector width (the counting and moments loops
/// vectorize).
struct Scan<'a> {
    spec: &'a RunSpec,
    start: u64,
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
            self.spec,
            self.start,
            self.cols,
            self.words,
            self.stat_cols,
            self.keep,
        )
    }
}

/// Counts and moments of one sub-block, from its records in columns (`cols[w * n + j]` is word
/// `w` of sample `start + j`); `keep` says what it also returns. Each count is its own pass over
/// the flag words.
#[inline(always)]
fn scan(
    spec: &RunSpec,
    start: u64,
    cols: &[u32],
    words: usize,
    stat_cols: &[(Source, String)],
    keep: Keep,
) -> Part {
    let n = cols.len() / words;
    let flags = &cols[(words - 1) * n..];
    let (inv_shift, inv_mask) = (spec.invalid_shift, rule_mask(spec.invalid_rules.len()));
    let (flag_shift, flag_mask) = (spec.flagged_shift, rule_mask(spec.flagged_rules.len()));
    let valid = |f: u32| (f >> inv_shift) & inv_mask == 0;
    let n_valid = count_where(flags, valid) as usize;
    let per_rule = |shift: u32, mask: u32, rules: usize| -> Vec<u64> {
        (0..rules)
            .map(|r| count_where(flags, |f| (((f >> shift) & mask) >> r) & 1 != 0))
            .collect()
    };
    let flagged_any = count_where(flags, |f| (f >> flag_shift) & flag_mask != 0);
    let limit_count = |bit: u32| count_where(flags, |f| valid(f) && f & bit != 0);
    let counts = Counts {
        n: n as u64,
        valid: n_valid as u64,
        limit: spec
            .limit_states
            .iter()
            .map(|l| limit_count(l.bit))
            .collect(),
        parts: spec
            .limit_states
            .iter()
            .flat_map(|l| {
                (0..l.parts.len()).map(move |i| {
                    let (all, none) = l.part_masks(i);
                    count_where(flags, |f| valid(f) && f & all == all && f & none == 0)
                })
            })
            .collect(),
        counters: spec.counters.iter().map(|c| limit_count(c.1)).collect(),
        invalid: if n_valid < n {
            per_rule(inv_shift, inv_mask, spec.invalid_rules.len())
        } else {
            vec![0; spec.invalid_rules.len()]
        },
        flagged: if flagged_any > 0 {
            per_rule(flag_shift, flag_mask, spec.flagged_rules.len())
        } else {
            vec![0; spec.flagged_rules.len()]
        },
        flagged_any,
        moments: Vec::with_capacity(stat_cols.len()),
    };
    let mut p = Part {
        counts,
        xs: Vec::new(),
        records: None,
    };
    // Positions of the valid samples, when some are not: every column's values are gathered
    // from them.
    let all_valid = n_valid == n;
    let at: Vec<usize> = if all_valid {
        Vec::new()
    } else {
        (0..n).filter(|&j| valid(flags[j])).collect()
    };
    let index_of = |j: usize| start + (if all_valid { j } else { at[j] }) as u64;
    let mut gathered: Vec<f32> = Vec::with_capacity(if all_valid { 0 } else { n_valid });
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
        let x = if all_valid {
            column
        } else {
            gathered.clear();
            gathered.extend(at.iter().map(|&j| column[j]));
            &gathered[..]
        };
        p.counts.moments.push(Moments::from_block(x, index_of));
        if keep.values {
            p.xs.push(x.to_vec());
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
                start: first,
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
    for p in parts {
        block.merge(&p.counts);
        values.push(p.xs);
        if let (Some(all), Some(r)) = (&mut records, &p.records) {
            all.extend_from(r, r.len());
        }
    }
    (block, values, records)
}
