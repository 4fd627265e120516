//! `dispersion run`: load a study, run it with a progress display, write the outputs.

use crate::cli::RunArgs;
use crate::run::{CsvSink, SampleSink, run, spec_of};
use crate::study::{DEFAULT_STUDY, Overrides, parse};
use anyhow::Context;
use std::io::{BufWriter, IsTerminal, Write};

/// Run a study; returns the process exit code (0, or 128 + the signal number after an
/// interrupt: 130 SIGINT, 143 SIGTERM, 129 SIGHUP).
pub fn run_command(args: &RunArgs) -> anyhow::Result<i32> {
    let (text, source) = match &args.study {
        Some(p) => (super::read_input(p)?, p.display().to_string()),
        None => (
            DEFAULT_STUDY.to_string(),
            "embedded default study".to_string(),
        ),
    };
    let ov = Overrides {
        samples: args.samples,
        seed: args.seed,
        backend: args.backend,
    };
    if args.threads == Some(0) {
        return Err(crate::error::InputError::one(
            "command line",
            crate::error::InputProblem::new("--threads", 0, "must be at least 1"),
        )
        .into());
    }
    let mut study = parse(&text, &source, &ov)?;
    if let Some(csv) = args.samples_csv {
        study.samples_csv = csv;
    }
    let out = &args.out;
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating output folder '{}'", out.display()))?;
    super::write_atomic(
        &out.join("study.resolved.toml"),
        study.resolved_toml().as_bytes(),
    )?;

    let spec = spec_of(&study)?;
    let block = spec.eval.block_samples().min(study.samples);
    let interrupt = super::signals::Interrupt::listen(format!(
        "interrupt: stopping after the current block of up to {block} samples; \
         the outputs will cover every block finished"
    ))
    .context("installing the signal handlers")?;

    let csv_path = out.join("samples.csv");
    if !study.samples_csv {
        // A samples.csv left by an earlier run would sit beside a summary it does not match.
        match std::fs::remove_file(&csv_path) {
            Ok(()) => eprintln!(
                "note: removed the samples.csv of an earlier run from '{}'",
                out.display()
            ),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => {
                return Err(anyhow::Error::new(e)
                    .context(format!("removing the stale '{}'", csv_path.display())));
            }
        }
    }
    let mut csv = if study.samples_csv {
        let f = std::fs::File::create(&csv_path)
            .with_context(|| format!("creating '{}'", csv_path.display()))?;
        Some(CsvSink::new(BufWriter::with_capacity(1 << 20, f), &spec)?)
    } else {
        None
    };
    let bar = progress_bar(study.samples);
    let mut last_line = std::time::Instant::now();
    let mut progress = |done: u64, total: u64| match &bar {
        Some(b) => b.set_position(done),
        None => {
            if last_line.elapsed().as_secs_f64() > 2.0 || done == total {
                eprintln!("progress: {done} / {total} samples");
                last_line = std::time::Instant::now();
            }
        }
    };
    let outcome = run(
        &study,
        &spec,
        study.backend,
        args.threads,
        csv.as_mut().map(|c| c as &mut dyn SampleSink),
        interrupt.flag(),
        &mut progress,
    )?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let Some(c) = csv {
        c.finish()
            .with_context(|| format!("writing '{}'", csv_path.display()))?;
    }
    if let Some(note) = &outcome.backend_note {
        eprintln!("note: {note}");
    }
    super::write_atomic(
        &out.join("summary.json"),
        outcome.summary.to_json().as_bytes(),
    )?;
    let mut stdout = std::io::stdout().lock();
    write!(stdout, "{}", outcome.summary.human())?;
    writeln!(stdout, "  outputs in {}", out.display())?;
    Ok(if outcome.interrupted {
        interrupt.exit_code()
    } else {
        0
    })
}

fn progress_bar(total: u64) -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let b = indicatif::ProgressBar::new(total);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:40} {pos}/{len} samples ({per_sec}, eta {eta}) {msg}",
    ) {
        b.set_style(style);
    }
    Some(b)
}
