//! `dispersion sample DIR --index I`: sample I of a run folder recomputed from its study and
//! seed (the counter-based generator draws any sample alone), printed as samples.csv's header
//! and row, byte for byte, and for a dual-spin sample the `simulate` line of its trajectory.

use crate::cli::SampleArgs;
use crate::engine::{Backend, BackendChoice};
use crate::error::{InputError, InputProblem};
use crate::report::samples_csv::{CsvSink, SampleSink};
use crate::run::spec_of;
use crate::store::merge::{read_shards, shards_study};
use crate::study::ModelKind;
use std::io::Write;

/// Print the sample; returns the exit code.
pub fn sample_command(args: &SampleArgs) -> anyhow::Result<i32> {
    let shards = read_shards(std::slice::from_ref(&args.dir))?;
    let (study, _) = shards_study(&shards)?;
    let spec = spec_of(&study)?;
    if args.index >= study.samples() {
        return Err(InputError::one(
            "command line",
            InputProblem::new(
                "--index",
                args.index,
                format!(
                    "must be a sample of the study's first replicate, 0..{} (samples.csv's \
                     index)",
                    study.samples()
                ),
            ),
        )
        .into());
    }
    let (mut backend, _) = Backend::open_on(
        BackendChoice::Cpu,
        Some(1),
        None,
        &spec.eval.kernels(),
        &spec.eval.trajectories(),
    )?;
    let words = spec.eval.record_words();
    let mut record = vec![0u32; words];
    spec.eval.eval(&mut backend, args.index, 1, &mut record)?;
    let mut sink = CsvSink::new(Vec::new(), &spec.columns)?;
    sink.block(args.index, &record, words)?;
    let text = sink.into_inner()?;
    let mut stdout = std::io::stdout().lock();
    stdout.write_all(&text)?;
    if study.model() != ModelKind::Penetration {
        let value = |name: &str| {
            spec.columns
                .floats
                .iter()
                .find(|c| c.1 == name)
                .map(|c| f32::from_bits(record[c.0]))
        };
        let line = crate::report::simulate_line(value);
        writeln!(stdout, "# trajectory: {line}")?;
    }
    Ok(0)
}
