//! run.json: which run a folder holds (study hash, seed, sampling contract, tool version, sample
//! range) and how far it got. Two runs are the same run when their identities are equal; only
//! then may one continue the other or their shards merge.

use crate::report::summary::{StopReason, rfc3339_utc};
use crate::run::Plan;
use crate::sampling::philox::RNG_CONTRACT;
use crate::stats::reduce::STATISTICS_CONTRACT;
use crate::study::Study;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// The manifest's file name in a run folder.
pub const MANIFEST_FILE: &str = "run.json";

/// The manifest's format tag.
const FORMAT: &str = "dispersion-run/1";

/// What decides a run's results, and so whether two folders hold the same run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Identity {
    pub study_hash: String,
    pub seed: u64,
    pub rng: String,
    /// The statistics contract: blocks reduced by another definition do not fold with these
    /// (empty in a store written before it was recorded).
    #[serde(default)]
    pub statistics: String,
    pub tool_version: String,
    /// Samples per replicate, replicates, samples per block.
    pub samples: u64,
    pub replicates: u32,
    pub block_samples: u64,
    /// The run's blocks of the study's [`Plan`], and their global sample range.
    pub blocks: [u64; 2],
    pub range: [u64; 2],
    pub samples_csv: bool,
}

impl Identity {
    /// The identity of a run of `blocks` of `study`.
    pub fn of(study: &Study, plan: &Plan, blocks: &Range<u64>) -> Self {
        let r = plan.samples_of(blocks);
        Self {
            study_hash: crate::report::summary::fnv1a_hex(study.results_toml().as_bytes()),
            seed: study.seed(),
            rng: RNG_CONTRACT.to_string(),
            statistics: STATISTICS_CONTRACT.to_string(),
            tool_version: env!("CARGO_PKG_VERSION").to_string(),
            samples: plan.samples,
            replicates: plan.replicates,
            block_samples: plan.block,
            blocks: [blocks.start, blocks.end],
            range: [r.start, r.end],
            samples_csv: study.samples_csv(),
        }
    }

    /// The same results over the same samples: equal but for `samples_csv`.
    pub fn same_results(&self, o: &Identity) -> bool {
        let csv = Self {
            samples_csv: self.samples_csv,
            ..o.clone()
        };
        *self == csv
    }

    /// Shards of one study: equal but for the range.
    pub fn same_study(&self, o: &Identity) -> bool {
        let range = Self {
            blocks: self.blocks,
            range: self.range,
            ..o.clone()
        };
        *self == range
    }

    /// The plan of the study.
    pub fn plan(&self) -> Plan {
        Plan {
            samples: self.samples,
            replicates: self.replicates,
            block: self.block_samples,
        }
    }

    /// The run's blocks.
    pub fn block_range(&self) -> Range<u64> {
        self.blocks[0]..self.blocks[1]
    }

    /// `study 0123abcd, seed 7, samples 0..65536 of 1000000`: for messages.
    pub fn describe(&self) -> String {
        format!(
            "study {}, seed {}, samples {}..{} of {}{}",
            self.study_hash,
            self.seed,
            self.range[0],
            self.range[1],
            self.plan().sample_at(self.plan().blocks()),
            if self.rng == RNG_CONTRACT && self.tool_version == env!("CARGO_PKG_VERSION") {
                String::new()
            } else {
                format!(", {} by dispersion {}", self.rng, self.tool_version)
            }
        )
    }
}

/// Where a run is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Started and not ended: running, or killed (then its lock is free).
    Running,
    /// Stopped by a signal; resumable.
    Interrupted,
    /// Ended on an error (a full disk); resumable from its last checkpoint.
    Failed,
    /// Every block done, or its `[stopping]` target reached.
    Complete,
}

impl Phase {
    /// Its name in run.json.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Running => "running",
            Phase::Interrupted => "interrupted",
            Phase::Failed => "failed",
            Phase::Complete => "complete",
        }
    }
}

/// run.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub format: String,
    pub study: String,
    #[serde(flatten)]
    pub identity: Identity,
    /// `K/N` of a `--shard K/N` run.
    pub shard: Option<String>,
    pub phase: Phase,
    pub samples_done: u64,
    /// Why it ended, once it has (`target reached`, `sample ceiling`).
    pub stop_reason: Option<String>,
    /// Samples the last checkpoint holds.
    pub checkpoint_samples: u64,
    pub updated_utc: String,
    /// `pid P on host H` of the process that wrote this.
    pub writer: String,
}

impl Manifest {
    /// A new run of `study`, nothing done.
    pub fn new(study: &Study, identity: Identity, shard: Option<String>) -> Self {
        Self {
            format: FORMAT.to_string(),
            study: study.name().to_string(),
            identity,
            shard,
            phase: Phase::Running,
            samples_done: 0,
            stop_reason: None,
            checkpoint_samples: 0,
            updated_utc: String::new(),
            writer: String::new(),
        }
    }

    /// The manifest as written now.
    pub fn to_json(&mut self) -> String {
        self.updated_utc = rfc3339_utc(std::time::SystemTime::now());
        self.writer = format!(
            "pid {} on host {}",
            std::process::id(),
            super::lock::host_name()
        );
        let mut text = serde_json::to_string_pretty(self).expect("a manifest serializes");
        text.push('\n');
        text
    }

    /// A manifest read back; `None` when it is not one of this format.
    pub fn parse(text: &str) -> Option<Self> {
        serde_json::from_str::<Self>(text)
            .ok()
            .filter(|m| m.format == FORMAT)
    }

    /// Record how the run stands.
    pub fn set(&mut self, phase: Phase, samples_done: u64, reason: Option<StopReason>) {
        self.phase = phase;
        self.samples_done = samples_done;
        self.stop_reason = reason.map(|r| {
            serde_json::to_value(r)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default()
        });
    }
}
