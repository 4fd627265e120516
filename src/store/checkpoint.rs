//! state.bin: a run's state ([`RunState`]) bit for bit, with the lengths of samples.csv and
//! values.bin it matches and the backend that computed it. Little-endian words, a checksum at
//! the end; own code rather than a serialization crate because every float must come back with
//! its bits. A run writes it at its checkpoints and when it ends; a resume and a merge read it.
//!
//! values.bin holds the values kept for the quantiles and the kept records, appended block by
//! block as the blocks finish (each block's kept values, column after column, f32; then its
//! kept records' indexes, u64, and their words, word after word, u32): up to 4 MiB a column
//! that would otherwise be rewritten at every checkpoint. Only its first bytes up to the
//! length a checkpoint records count.

use crate::engine::AdapterDescription;
use crate::report::summary::StopReason;
use crate::run::records::Records;
use crate::run::state::BlockRecord;
use crate::run::{BackendInfo, Counts, RunState};
use crate::stats::Moments;
use crate::stats::quantile::ChunkTail;
use std::io::{Seek, Write};
use std::path::Path;

/// The state's file name in a run folder.
pub const STATE_FILE: &str = "state.bin";

/// The kept values' file name in a run folder.
pub const VALUES_FILE: &str = "values.bin";

const MAGIC: &[u8; 8] = b"DSPSTAT2";

/// A state read back.
pub struct Saved {
    pub state: RunState,
    /// Bytes of samples.csv the state covers (0 without one).
    pub csv_bytes: u64,
    /// Bytes of values.bin it covers.
    pub values_bytes: u64,
    pub backend: BackendInfo,
}

/// The bytes of state.bin.
pub fn encode(
    state: &RunState,
    (csv_bytes, values_bytes): (u64, u64),
    backend: &BackendInfo,
) -> Vec<u8> {
    let mut w = Writer(Vec::with_capacity(1 << 16));
    w.0.extend_from_slice(MAGIC);
    let p = state.plan;
    for x in [
        p.samples,
        u64::from(p.replicates),
        p.block,
        state.range.start,
        state.range.end,
    ] {
        w.u64(x);
    }
    w.u64(match state.stopped {
        None | Some(StopReason::Interrupted) => 0,
        Some(StopReason::TargetReached) => 1,
        Some(StopReason::SampleCeiling) => 2,
    });
    w.u64(csv_bytes);
    w.u64(values_bytes);
    let a = &backend.adapter;
    for s in [
        &backend.kind,
        &a.name,
        &a.device_type,
        &a.backend,
        &a.driver,
    ] {
        w.str(s);
    }
    w.u64(state.blocks().len() as u64);
    for b in state.blocks() {
        w.u64(b.block);
        w.u64(b.kept);
        w.u64(b.records);
        w.counts(&b.counts);
    }
    w.u64(state.values().len() as u64);
    let sum = fnv1a64(&w.0);
    w.u64(sum);
    w.0
}

/// `bytes` and the kept values `values` (values.bin) read back into `fresh` (the new state of
/// the same run: it gives the plan, the range and the shape each block must have); an error
/// says what does not fit.
pub fn decode(bytes: &[u8], values: &[u8], fresh: RunState) -> Result<Saved, String> {
    let body = bytes
        .len()
        .checked_sub(8)
        .filter(|&n| n >= MAGIC.len() && &bytes[..MAGIC.len()] == MAGIC)
        .ok_or("not a dispersion state file")?;
    let sum = u64::from_le_bytes(bytes[body..].try_into().expect("8 bytes"));
    if fnv1a64(&bytes[..body]) != sum {
        return Err("its checksum does not match (a damaged file)".into());
    }
    let mut r = Reader {
        bytes: &bytes[MAGIC.len()..body],
    };
    let p = fresh.plan;
    let head = [
        p.samples,
        u64::from(p.replicates),
        p.block,
        fresh.range.start,
        fresh.range.end,
    ];
    for want in head {
        if r.u64()? != want {
            return Err("it is of another study or range".into());
        }
    }
    let stopped = match r.u64()? {
        0 => None,
        1 => Some(StopReason::TargetReached),
        2 => Some(StopReason::SampleCeiling),
        x => return Err(format!("unknown stop reason {x}")),
    };
    let csv_bytes = r.u64()?;
    let values_bytes = r.u64()?;
    let kind = r.str()?;
    let adapter = AdapterDescription {
        name: r.str()?,
        device_type: r.str()?,
        backend: r.str()?,
        driver: r.str()?,
    };
    let n = r.u64()?;
    let mut blocks = Vec::new();
    for i in 0..n {
        let block = r.u64()?;
        let kept = r.u64()?;
        let records = r.u64()?;
        let counts = r.counts()?;
        if block != fresh.range.start + i || !counts.same_shape(fresh.zeros()) {
            return Err(format!("block {block} does not fit the study"));
        }
        blocks.push(BlockRecord {
            block,
            counts,
            kept,
            records,
        });
    }
    if r.u64()? != fresh.values().len() as u64 {
        return Err("its columns are not the study's".into());
    }
    let columns = (fresh.values().len(), fresh.records().words.len());
    let (values, records) = read_values(values, values_bytes, &blocks, columns)?;
    if !r.bytes.is_empty() {
        return Err("it has bytes past its end".into());
    }
    Ok(Saved {
        state: fresh.restore(blocks, values, records, stopped),
        csv_bytes,
        values_bytes,
        backend: BackendInfo { kind, adapter },
    })
}

/// Each column's kept values and the kept records from the first `len` bytes of values.bin,
/// block by block; `columns`: (statistics columns, record words).
fn read_values(
    bytes: &[u8],
    len: u64,
    blocks: &[BlockRecord],
    (columns, words): (usize, usize),
) -> Result<(Vec<Vec<f32>>, Records), String> {
    let len = usize::try_from(len).map_err(|_| "a bad length")?;
    let want: usize = blocks
        .iter()
        .map(|b| 4 * (b.kept as usize * columns + b.records as usize * (2 + words)))
        .sum();
    if bytes.len() < len || want != len {
        return Err(format!(
            "needs {want} bytes of {VALUES_FILE}, which has {} ({len} checkpointed)",
            bytes.len()
        ));
    }
    let mut values = vec![Vec::new(); columns];
    let mut records = Records::empty(words);
    let mut rest = &bytes[..len];
    let mut take = |n: usize| {
        let (head, tail) = rest.split_at(n);
        rest = tail;
        head
    };
    let word = |c: &[u8]| u32::from_le_bytes(c.try_into().expect("4 bytes"));
    for b in blocks {
        let (kept, n) = (b.kept as usize, b.records as usize);
        for v in &mut values {
            v.extend(
                take(4 * kept)
                    .chunks_exact(4)
                    .map(|c| f32::from_bits(word(c))),
            );
        }
        let index = take(8 * n).chunks_exact(8);
        records
            .index
            .extend(index.map(|c| u64::from_le_bytes(c.try_into().expect("8 bytes"))));
        for w in &mut records.words {
            w.extend(take(4 * n).chunks_exact(4).map(word));
        }
    }
    Ok((values, records))
}

/// Every value and record `state` kept, in values.bin's layout.
fn all_values(state: &RunState) -> Vec<u8> {
    let columns: Vec<Vec<f32>> = state
        .values()
        .iter()
        .map(|v| v.values().collect())
        .collect();
    let mut out = Vec::new();
    let (mut at, mut record) = (0, 0);
    for b in state.blocks() {
        let kept = b.kept as usize;
        for c in &columns {
            out.extend_from_slice(&le_bytes(&c[at..at + kept]));
        }
        at += kept;
        let n = b.records as usize;
        out.extend_from_slice(&records_bytes(state.records(), record, n));
        record += n;
    }
    out
}

/// Records `from..from + n` of `r` in values.bin's layout: indexes, then word after word.
fn records_bytes(r: &Records, from: usize, n: usize) -> Vec<u8> {
    let at = from..from + n;
    let mut out = Vec::with_capacity(8 * n + 4 * n * r.words.len());
    for i in &r.index[at.clone()] {
        out.extend_from_slice(&i.to_le_bytes());
    }
    for w in &r.words {
        out.extend_from_slice(&le_bytes(bytemuck::cast_slice(&w[at.clone()])));
    }
    out
}

/// `values` as little-endian bytes: the floats' own memory on a little-endian machine (a
/// conversion a byte at a time cost more than the writes of values.bin).
fn le_bytes(values: &[f32]) -> std::borrow::Cow<'_, [u8]> {
    if cfg!(target_endian = "little") {
        std::borrow::Cow::Borrowed(bytemuck::cast_slice(values))
    } else {
        values.iter().flat_map(|x| x.to_le_bytes()).collect()
    }
}

/// values.bin as a run writes it: the values each block kept, appended as it finishes by a
/// thread of its own, so that the writes overlap the next blocks (its first blocks write 4 MiB
/// a column).
pub struct ValuesFile {
    appender: Option<Appender>,
    bytes: u64,
}

/// What goes to values.bin: bytes, or a column's kept values as the quantile store's shared
/// chunks, which the writer thread turns into bytes (no copy on the run's thread).
enum Piece {
    Bytes(Vec<u8>),
    Chunks(Vec<ChunkTail>),
}

impl Piece {
    fn len(&self) -> u64 {
        match self {
            Piece::Bytes(b) => b.len() as u64,
            Piece::Chunks(c) => c.iter().map(|(c, from)| 4 * (c.len() - from) as u64).sum(),
        }
    }
}

/// The thread that appends to values.bin, and the pieces on their way to it.
struct Appender {
    to: std::sync::mpsc::SyncSender<Piece>,
    thread: std::thread::JoinHandle<std::io::Result<std::fs::File>>,
}

impl Appender {
    fn start(file: std::fs::File) -> Self {
        // A few blocks' columns at most in flight: what a slow disk can hold back.
        let (to, from) = std::sync::mpsc::sync_channel::<Piece>(64);
        let thread = std::thread::spawn(move || {
            let mut out = std::io::BufWriter::with_capacity(1 << 20, file);
            for piece in from {
                match piece {
                    Piece::Bytes(b) => out.write_all(&b)?,
                    Piece::Chunks(chunks) => {
                        for (c, from) in chunks {
                            out.write_all(&le_bytes(&c[from..]))?;
                        }
                    }
                }
            }
            out.into_inner()
                .map_err(std::io::IntoInnerError::into_error)
        });
        Self { to, thread }
    }

    /// Wait until everything sent is written; the file back, or the write's error.
    fn finish(self) -> std::io::Result<std::fs::File> {
        drop(self.to);
        self.thread
            .join()
            .map_err(|_| std::io::Error::other("the values.bin writer panicked"))?
    }
}

impl ValuesFile {
    /// Start values.bin in `dir`, empty.
    pub fn create(dir: &Path) -> std::io::Result<Self> {
        let file = std::fs::File::create(dir.join(VALUES_FILE))?;
        Ok(Self::from(file, 0))
    }

    /// Continue values.bin in `dir` after its first `len` bytes (a checkpoint's).
    pub fn resume(dir: &Path, len: u64) -> std::io::Result<Self> {
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .open(dir.join(VALUES_FILE))?;
        file.set_len(len)?;
        file.seek(std::io::SeekFrom::End(0))?;
        Ok(Self::from(file, len))
    }

    fn from(file: std::fs::File, bytes: u64) -> Self {
        Self {
            appender: Some(Appender::start(file)),
            bytes,
        }
    }

    /// Append what the last block of `state` kept.
    pub fn append_last(&mut self, state: &RunState) -> std::io::Result<()> {
        let Some(b) = state.blocks().last() else {
            return Ok(());
        };
        if b.kept > 0 {
            for v in state.values() {
                self.send(Piece::Chunks(v.tail(b.kept as usize)))?;
            }
        }
        let records = state.records();
        let n = b.records as usize;
        if n > 0 {
            self.send(Piece::Bytes(records_bytes(records, records.len() - n, n)))?;
        }
        Ok(())
    }

    /// Append what every block of `state` kept (a merged run's).
    pub fn append_all(&mut self, state: &RunState) -> std::io::Result<()> {
        self.send(Piece::Bytes(all_values(state)))
    }

    fn send(&mut self, piece: Piece) -> std::io::Result<()> {
        let n = piece.len();
        let appender = self.appender.as_ref().ok_or_else(gone)?;
        if appender.to.send(piece).is_err() {
            // The thread stopped at a write error: that error is the one to report.
            self.appender.take().ok_or_else(gone)?.finish()?;
            return Err(gone());
        }
        self.bytes += n;
        Ok(())
    }

    /// Wait until everything appended is handed to the system, and with `durable` until it is
    /// on the disk; the bytes so far.
    pub fn flush(&mut self, durable: bool) -> std::io::Result<u64> {
        let file = self.appender.take().ok_or_else(gone)?.finish()?;
        if durable {
            file.sync_data()?;
        }
        self.appender = Some(Appender::start(file));
        Ok(self.bytes)
    }
}

/// The error of a values.bin whose writer stopped at an earlier error.
fn gone() -> std::io::Error {
    std::io::Error::other("values.bin stopped at an earlier write error")
}

/// FNV-1a, 64 bits, eight bytes at a time folded in order.
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for &b in bytes {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

struct Writer(Vec<u8>);

impl Writer {
    fn u64(&mut self, x: u64) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.0.extend_from_slice(s.as_bytes());
    }
    fn list(&mut self, xs: &[u64]) {
        self.u64(xs.len() as u64);
        xs.iter().for_each(|&x| self.u64(x));
    }
    fn counts(&mut self, c: &Counts) {
        self.u64(c.n);
        self.u64(c.valid);
        for xs in [&c.limit, &c.parts, &c.counters, &c.invalid, &c.flagged] {
            self.list(xs);
        }
        self.u64(c.flagged_any);
        self.u64(c.moments.len() as u64);
        for m in &c.moments {
            m.to_words().iter().for_each(|&x| self.u64(x));
        }
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.bytes.len() < n {
            return Err("it ends early (a damaged file)".into());
        }
        let (head, rest) = self.bytes.split_at(n);
        self.bytes = rest;
        Ok(head)
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn len(&mut self) -> Result<usize, String> {
        let n = self.u64()?;
        usize::try_from(n)
            .ok()
            .filter(|&n| n <= self.bytes.len())
            .ok_or_else(|| "a bad length".to_string())
    }
    fn str(&mut self) -> Result<String, String> {
        let n = self.len()?;
        String::from_utf8(self.take(n)?.to_vec()).map_err(|_| "a bad string".to_string())
    }
    fn list(&mut self) -> Result<Vec<u64>, String> {
        let n = self.len()?;
        (0..n).map(|_| self.u64()).collect()
    }
    fn counts(&mut self) -> Result<Counts, String> {
        let (n, valid) = (self.u64()?, self.u64()?);
        let (limit, parts, counters) = (self.list()?, self.list()?, self.list()?);
        let (invalid, flagged) = (self.list()?, self.list()?);
        let flagged_any = self.u64()?;
        let columns = self.len()?;
        let moments = (0..columns)
            .map(|_| {
                let mut w = [0u64; Moments::WORDS];
                for x in &mut w {
                    *x = self.u64()?;
                }
                Ok(Moments::from_words(&w))
            })
            .collect::<Result<_, String>>()?;
        Ok(Counts {
            n,
            valid,
            limit,
            parts,
            counters,
            invalid,
            flagged,
            flagged_any,
            moments,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::BackendChoice;
    use crate::run::{RunRequest, new_state, run, spec_of};
    use crate::study::{DEFAULT_STUDY, Overrides, parse};
    use std::sync::atomic::AtomicBool;

    #[test]
    fn a_state_comes_back_bit_for_bit_and_a_damaged_one_is_refused() {
        let ov = Overrides {
            samples: Some(70_000),
            ..Overrides::default()
        };
        let study = parse(DEFAULT_STUDY, "default", &ov).expect("the default study");
        let spec = spec_of(&study).expect("its spec");
        let stop = AtomicBool::new(false);
        let done = run(
            &study,
            &spec,
            RunRequest::whole(&study, &spec, BackendChoice::Cpu, &stop),
        )
        .expect("a run");
        let state = &done.state;
        let values = all_values(state);
        let bytes = encode(state, (1234, values.len() as u64), &done.backend);
        let fresh = || new_state(&study, &spec, state.range.clone());
        let back = decode(&bytes, &values, fresh()).unwrap_or_else(|e| panic!("decodes: {e}"));
        assert_eq!(
            back.state.blocks(),
            state.blocks(),
            "every block's counts and moments"
        );
        assert_eq!(back.state.total(), state.total(), "the fold");
        assert_eq!(
            (back.csv_bytes, back.backend),
            (1234, done.backend.clone()),
            "the rest"
        );
        let kept = |s: &RunState| -> Vec<u32> {
            s.values()
                .iter()
                .flat_map(|v| v.values().map(f32::to_bits))
                .collect()
        };
        assert_eq!(kept(&back.state), kept(state), "the kept values");
        assert_eq!(back.state.records(), state.records(), "the kept records");
        assert!(
            state.records().len() == crate::run::records::RECORD_CAP,
            "the records of {} valid samples",
            state.records().len()
        );
        assert_eq!(
            back.state.stopped,
            Some(StopReason::SampleCeiling),
            "why it ended"
        );

        let mut damaged = bytes.clone();
        damaged[100] ^= 1;
        let e = decode(&damaged, &values, fresh()).err().expect("refused");
        assert!(e.contains("checksum"), "{e}");
        let e = decode(&bytes, &values[..values.len() - 4], fresh())
            .err()
            .expect("refused");
        assert!(e.contains(VALUES_FILE), "a short values.bin: {e}");
        let other = new_state(&study, &spec, 0..1);
        let e = decode(&bytes, &values, other).err().expect("refused");
        assert!(e.contains("another study or range"), "{e}");
    }
}
