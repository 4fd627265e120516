//! What a run has computed, block by block: enough to resume it after a kill and to merge
//! shards into the bits of one run. Each block's counts and moments start from zero, and the
//! run's totals are the fold of its blocks in index order, so they depend on the blocks only,
//! never on where a run was stopped, resumed or split.

use super::records::{RECORD_CAP, Records};
use super::{QUANTILE_CAP, RunSpec};
use crate::methods::BATCH_POINTS;
use crate::report::summary::StopReason;
use crate::stats::{Moments, QuantileStore};
use crate::study::{Method, Study};
use std::ops::Range;

/// The blocks of a study, replicate after replicate: block `g` is block
/// `g % per_replicate()` of replicate `g / per_replicate()`. A sample's global index is
/// `replicate * samples + index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Plan {
    pub samples: u64,
    pub replicates: u32,
    /// Samples per block (the model's; the last block of a replicate may be shorter).
    pub block: u64,
}

/// Where a block lies in its replicate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlockAt {
    pub replicate: u32,
    /// Its first sample, within the replicate.
    pub start: u64,
    pub count: u64,
}

impl Plan {
    /// The plan of `study` run by `spec`. Importance sampling's blocks are its batches of
    /// points (one replicate): its shards are runs of batches.
    pub fn of(study: &Study, spec: &RunSpec) -> Self {
        match study.method().method {
            Method::Importance { .. } => Self {
                samples: study.samples(),
                replicates: 1,
                block: BATCH_POINTS as u64,
            },
            _ => Self {
                samples: study.samples(),
                replicates: study.replicates(),
                block: spec.eval.block_samples(),
            },
        }
    }

    /// Blocks of one replicate.
    pub fn per_replicate(&self) -> u64 {
        self.samples.div_ceil(self.block)
    }

    /// Blocks of the study.
    pub fn blocks(&self) -> u64 {
        self.per_replicate() * u64::from(self.replicates)
    }

    /// Block `g`.
    pub fn block(&self, g: u64) -> BlockAt {
        let (r, b) = (g / self.per_replicate(), g % self.per_replicate());
        let start = b * self.block;
        BlockAt {
            replicate: r as u32,
            start,
            count: (self.samples - start).min(self.block),
        }
    }

    /// Global index of the first sample of block `g` (`blocks()` gives the study's samples).
    pub fn sample_at(&self, g: u64) -> u64 {
        let (r, b) = (g / self.per_replicate(), g % self.per_replicate());
        r * self.samples + (b * self.block).min(self.samples)
    }

    /// Global sample range of the blocks `blocks`.
    pub fn samples_of(&self, blocks: &Range<u64>) -> Range<u64> {
        self.sample_at(blocks.start)..self.sample_at(blocks.end)
    }

    /// Shard `k` of `n` (from 0): the `k`-th of `n` contiguous runs of blocks of near-equal
    /// length.
    pub fn shard(&self, k: u64, n: u64) -> Range<u64> {
        let b = u128::from(self.blocks());
        let at = |i: u64| (b * u128::from(i) / u128::from(n)) as u64;
        at(k)..at(k + 1)
    }

    /// The block at global sample index `s`, if a block starts there (or `s` is the end).
    pub fn block_starting_at(&self, s: u64) -> Option<u64> {
        let (r, i) = (s / self.samples, s % self.samples);
        let g = r * self.per_replicate() + i / self.block;
        (i % self.block == 0 && g <= self.blocks()).then_some(g)
    }
}

/// The counts and moments of some samples (a sub-block, a block, a replicate, a run).
#[derive(Debug, Clone, PartialEq)]
pub struct Counts {
    pub n: u64,
    pub valid: u64,
    pub limit: Vec<u64>,
    /// Counts of the limit states' parts, in limit-state then part order.
    pub parts: Vec<u64>,
    pub counters: Vec<u64>,
    pub invalid: Vec<u64>,
    pub flagged: Vec<u64>,
    pub flagged_any: u64,
    pub moments: Vec<Moments>,
}

impl Counts {
    /// Nothing counted, shaped for `spec` with `columns` statistics columns.
    pub fn zeros(spec: &RunSpec, columns: usize) -> Self {
        Self {
            n: 0,
            valid: 0,
            limit: vec![0; spec.limit_states.len()],
            parts: vec![0; spec.limit_states.iter().map(|l| l.parts.len()).sum()],
            counters: vec![0; spec.counters.len()],
            invalid: vec![0; spec.invalid_rules.len()],
            flagged: vec![0; spec.flagged_rules.len()],
            flagged_any: 0,
            moments: vec![Moments::new(); columns],
        }
    }

    /// Fold `o` (the samples after these) in.
    pub fn merge(&mut self, o: &Counts) {
        fn add(into: &mut [u64], from: &[u64]) {
            for (a, b) in into.iter_mut().zip(from) {
                *a += b;
            }
        }
        self.n += o.n;
        self.valid += o.valid;
        add(&mut self.limit, &o.limit);
        add(&mut self.parts, &o.parts);
        add(&mut self.counters, &o.counters);
        add(&mut self.invalid, &o.invalid);
        add(&mut self.flagged, &o.flagged);
        self.flagged_any += o.flagged_any;
        for (m, om) in self.moments.iter_mut().zip(&o.moments) {
            m.merge(om);
        }
    }

    /// Whether `o` has this shape (a saved block read back against the spec).
    pub fn same_shape(&self, o: &Counts) -> bool {
        (
            self.limit.len(),
            self.parts.len(),
            self.counters.len(),
            self.invalid.len(),
            self.flagged.len(),
            self.moments.len(),
        ) == (
            o.limit.len(),
            o.parts.len(),
            o.counters.len(),
            o.invalid.len(),
            o.flagged.len(),
            o.moments.len(),
        )
    }
}

/// One finished block: its counts (the per-block history) and how many values it gave the
/// quantile store and records the kept records.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockRecord {
    /// Its global index in the [`Plan`].
    pub block: u64,
    pub counts: Counts,
    pub kept: u64,
    pub records: u64,
}

/// The state of a run over a range of blocks: its finished blocks in order, the values kept for
/// the quantiles (the first [`QUANTILE_CAP`] valid samples of the range), the records of the
/// first [`RECORD_CAP`], and the folds of the blocks (the whole range and each replicate).
pub struct RunState {
    pub plan: Plan,
    pub range: Range<u64>,
    blocks: Vec<BlockRecord>,
    values: Vec<QuantileStore>,
    records: Records,
    total: Counts,
    replicates: Vec<(u32, Counts)>,
    zeros: Counts,
    /// Why the run ended, once it has (`None`: more blocks to go).
    pub stopped: Option<StopReason>,
}

impl RunState {
    /// Nothing done yet over `range`, with records of `words` words.
    pub fn new(plan: Plan, range: Range<u64>, zeros: Counts, words: usize) -> Self {
        Self {
            plan,
            range,
            blocks: Vec::new(),
            values: (0..zeros.moments.len())
                .map(|_| QuantileStore::default())
                .collect(),
            records: Records::empty(words),
            total: zeros.clone(),
            replicates: Vec::new(),
            zeros,
            stopped: None,
        }
    }

    /// The next block to run.
    pub fn next_block(&self) -> u64 {
        self.range.start + self.blocks.len() as u64
    }

    /// Samples done.
    pub fn samples_done(&self) -> u64 {
        self.total.n
    }

    /// Room left in the quantile store.
    pub fn room(&self) -> usize {
        QUANTILE_CAP.saturating_sub(self.values.first().map_or(0, QuantileStore::len))
    }

    /// Room left in the kept records.
    pub fn record_room(&self) -> usize {
        RECORD_CAP.saturating_sub(self.records.len())
    }

    /// Add the next block: its counts, per sub-block each column's valid values, and its valid
    /// records (if there is room for them).
    pub fn push(&mut self, counts: Counts, values: Vec<Vec<Vec<f32>>>, records: Option<&Records>) {
        let before = self.values.first().map_or(0, QuantileStore::len);
        for part in values {
            for (store, x) in self.values.iter_mut().zip(part) {
                store.push(x, QUANTILE_CAP);
            }
        }
        let kept = self.values.first().map_or(0, QuantileStore::len) - before;
        let room = self.record_room();
        let taken = records.map_or(0, |r| self.records.extend_from(r, room));
        let block = self.next_block();
        self.fold(block, &counts);
        self.blocks.push(BlockRecord {
            block,
            counts,
            kept: kept as u64,
            records: taken as u64,
        });
    }

    /// This new state with `blocks` (in order from `range.start`), each column's kept values
    /// and the kept records read back.
    pub fn restore(
        mut self,
        blocks: Vec<BlockRecord>,
        values: Vec<Vec<f32>>,
        records: Records,
        stopped: Option<StopReason>,
    ) -> Self {
        for b in &blocks {
            self.fold(b.block, &b.counts);
        }
        self.blocks = blocks;
        self.values = values.into_iter().map(QuantileStore::from_values).collect();
        self.records = records;
        self.stopped = stopped;
        self
    }

    /// The shape of a block's counts: the zeros a new state started from.
    pub fn zeros(&self) -> &Counts {
        &self.zeros
    }

    fn fold(&mut self, block: u64, counts: &Counts) {
        self.total.merge(counts);
        let r = self.plan.block(block).replicate;
        match self.replicates.last_mut() {
            Some((last, c)) if *last == r => c.merge(counts),
            // A fold from zero starts as a copy of its first block (`Moments::merge`).
            _ => {
                self.replicates.push((r, counts.clone()));
            }
        }
    }

    /// The finished blocks, in order.
    pub fn blocks(&self) -> &[BlockRecord] {
        &self.blocks
    }

    /// Each column's kept values.
    pub fn values(&self) -> &[QuantileStore] {
        &self.values
    }

    /// The kept records, in sample order.
    pub fn records(&self) -> &Records {
        &self.records
    }

    /// The fold of every finished block.
    pub fn total(&self) -> &Counts {
        &self.total
    }

    /// The fold of each replicate's finished blocks, by replicate.
    pub fn replicates(&self) -> &[(u32, Counts)] {
        &self.replicates
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 2 replicates of 150 000 samples in blocks of 65 536: 3 blocks each, the last short.
    const PLAN: Plan = Plan {
        samples: 150_000,
        replicates: 2,
        block: 65_536,
    };

    #[test]
    fn blocks_run_replicate_after_replicate_with_a_short_last_block() {
        assert_eq!(
            (PLAN.per_replicate(), PLAN.blocks()),
            (3, 6),
            "block counts"
        );
        let at = |g| {
            let b = PLAN.block(g);
            (b.replicate, b.start, b.count)
        };
        assert_eq!(at(2), (0, 131_072, 18_928), "replicate 0's short block");
        assert_eq!(at(3), (1, 0, 65_536), "replicate 1 starts over");
        assert_eq!(
            (PLAN.sample_at(3), PLAN.sample_at(6)),
            (150_000, 300_000),
            "global indexes"
        );
        assert_eq!(
            PLAN.block_starting_at(215_536),
            Some(4),
            "replicate 1, block 1"
        );
        assert_eq!(PLAN.block_starting_at(300_000), Some(6), "the end");
        assert_eq!(PLAN.block_starting_at(65_537), None, "inside a block");
    }

    #[test]
    fn shards_cover_every_block_once_in_near_equal_runs() {
        for n in 1..=6 {
            let parts: Vec<Range<u64>> = (0..n).map(|k| PLAN.shard(k, n)).collect();
            assert_eq!(parts[0].start, 0, "{n} shards start at 0");
            assert_eq!(
                parts[n as usize - 1].end,
                6,
                "{n} shards end at the last block"
            );
            for w in parts.windows(2) {
                assert_eq!(w[0].end, w[1].start, "{n} shards are contiguous");
            }
            let lens: Vec<u64> = parts.iter().map(|p| p.end - p.start).collect();
            let (lo, hi) = (lens.iter().min(), lens.iter().max());
            assert!(hi.zip(lo).is_some_and(|(h, l)| h - l <= 1), "{n}: {lens:?}");
        }
    }
}
