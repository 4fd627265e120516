//! samples.csv: one row per sample, the float columns of its record, its limit states' margins,
//! then its flag columns.
//! Floats print in the shortest round-trip form (ryu), so identical bits give identical text.

use crate::model::margin::MarginWords;
use std::io::Write;

/// A group of flag bits printed as one integer column: `(flags >> shift) & mask`.
#[derive(Debug, Clone)]
pub struct FlagColumn {
    pub name: &'static str,
    pub shift: u32,
    pub mask: u32,
}

impl FlagColumn {
    /// A one-bit column for flag `bit`.
    pub fn bit(name: &'static str, bit: u32) -> Self {
        Self {
            name,
            shift: bit.trailing_zeros(),
            mask: 1,
        }
    }
}

/// How a record reads as a row: its float columns, and its flag columns after them (the flags
/// are the record's last word).
#[derive(Debug, Clone)]
pub struct SampleColumns {
    /// Float columns: (record word, name).
    pub floats: Vec<(usize, &'static str)>,
    /// The margins of the limit states, `g_<id>`, after the floats (`run::spec_of` sets them
    /// from the limit states).
    pub margins: Vec<(String, MarginWords)>,
    /// Float columns whose values are whole numbers (counts, codes): written without a
    /// fraction (`12004`, not `12004.0`).
    pub integers: Vec<&'static str>,
    /// Flag columns, after the floats.
    pub flags: Vec<FlagColumn>,
}

/// Where a run sends its per-sample rows.
pub trait SampleSink: Send {
    /// Rows of one block, in index order.
    fn block(&mut self, start: u64, records: &[u32], words: usize) -> std::io::Result<()>;
    /// Put every row written on the disk; the bytes written so far (a checkpoint records them).
    fn sync(&mut self) -> std::io::Result<u64>;
}

/// A writer that can put what it was given on the disk.
pub trait SyncWrite: Write {
    fn sync(&mut self) -> std::io::Result<()>;
}

/// In memory, everything is where it will stay.
impl SyncWrite for Vec<u8> {
    fn sync(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Rows formatted per parallel task; the text does not depend on it.
const TASK_ROWS: usize = 2048;

/// The samples.csv writer, into the writer it is given.
pub struct CsvSink<W: Write> {
    out: W,
    /// Bytes written, the header included.
    written: u64,
    /// Record word of each float column, and whether it is written as an integer.
    words: Vec<(usize, bool)>,
    margins: Vec<MarginWords>,
    flags: Vec<FlagColumn>,
}

impl<W: Write> CsvSink<W> {
    /// Write the header and return the sink.
    pub fn new(out: W, columns: &SampleColumns) -> std::io::Result<Self> {
        let names: Vec<&str> = columns
            .floats
            .iter()
            .map(|c| c.1)
            .chain(columns.margins.iter().map(|m| m.0.as_str()))
            .chain(columns.flags.iter().map(|f| f.name))
            .collect();
        let mut sink = Self::continuing(out, columns, 0);
        let header = format!("index,{}\n", names.join(","));
        sink.out.write_all(header.as_bytes())?;
        sink.written += header.len() as u64;
        Ok(sink)
    }

    /// The sink of a samples.csv whose first `written` bytes (header and rows) are in `out`
    /// already: a resumed run's.
    pub fn continuing(out: W, columns: &SampleColumns, written: u64) -> Self {
        Self {
            out,
            written,
            words: columns
                .floats
                .iter()
                .map(|c| (c.0, columns.integers.contains(&c.1)))
                .collect(),
            margins: columns.margins.iter().map(|m| m.1).collect(),
            flags: columns.flags.clone(),
        }
    }

    /// Hand every row written to the writer (flushed); the bytes written so far.
    pub fn flush(&mut self) -> std::io::Result<u64> {
        self.out.flush()?;
        Ok(self.written)
    }

    /// Flush everything written and hand the writer back, for the caller to put in place.
    pub fn into_inner(mut self) -> std::io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

impl<W: SyncWrite + Send> SampleSink for CsvSink<W> {
    fn sync(&mut self) -> std::io::Result<u64> {
        self.out.sync()?;
        Ok(self.written)
    }

    fn block(&mut self, start: u64, records: &[u32], words: usize) -> std::io::Result<()> {
        use rayon::prelude::*;
        use std::fmt::Write as _;
        // Rows are formatted in parallel, a chunk per task, and written in index order.
        let texts: Vec<String> = records
            .par_chunks(TASK_ROWS * words)
            .enumerate()
            .map(|(c, recs)| {
                let mut text = String::with_capacity(recs.len() * 12);
                let first = start + (c * TASK_ROWS) as u64;
                for (j, rec) in recs.chunks_exact(words).enumerate() {
                    let _ = write!(text, "{}", first + j as u64);
                    for &(w, integer) in &self.words {
                        text.push(',');
                        let v = f32::from_bits(rec[w]);
                        if integer && v.is_finite() && v.fract() == 0.0 {
                            let _ = write!(text, "{}", v as i64);
                        } else {
                            super::push_f32(&mut text, v);
                        }
                    }
                    for m in &self.margins {
                        text.push(',');
                        super::push_f32(&mut text, m.at(|w| f32::from_bits(rec[w])));
                    }
                    let fl = rec[words - 1];
                    for f in &self.flags {
                        let _ = write!(text, ",{}", (fl >> f.shift) & f.mask);
                    }
                    text.push('\n');
                }
                text
            })
            .collect();
        for t in texts {
            self.out.write_all(t.as_bytes())?;
            self.written += t.len() as u64;
        }
        Ok(())
    }
}
