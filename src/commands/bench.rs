//! `dispersion bench`: samples per second of the full pipeline (sampling + model + statistics)
//! of the embedded default study, on the CPU with one and all threads and on the GPU.

use crate::cli::BenchArgs;
use crate::engine::{AdapterPolicy, BackendChoice, GpuContext};
use crate::run::run;
use crate::study::{DEFAULT_STUDY, Overrides, parse};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// One row of the table.
pub struct BenchRow {
    /// "kernel" (sampling + model into records) or "pipeline" (+ statistics).
    pub stage: &'static str,
    pub backend: String,
    pub threads: String,
    pub device: String,
    pub samples: u64,
    pub seconds: f64,
}

impl BenchRow {
    /// Throughput.
    pub fn rate(&self) -> f64 {
        self.samples as f64 / self.seconds
    }
}

fn time_run(
    samples: u64,
    choice: BackendChoice,
    threads: Option<usize>,
) -> anyhow::Result<(f64, String)> {
    let ov = Overrides {
        samples: Some(samples),
        seed: None,
        backend: Some(choice),
    };
    let mut study = parse(DEFAULT_STUDY, "embedded default study", &ov)?;
    study.samples_csv = false;
    let stop = AtomicBool::new(false);
    // Warm-up (pipeline build, page faults) outside the timed run.
    let mut warm = study.clone();
    warm.samples = warm.samples.min(1 << 16);
    let spec = crate::run::spec_of(&study)?;
    run(&warm, &spec, choice, threads, None, &stop, &mut |_, _| {})?;
    let t = Instant::now();
    let out = run(&study, &spec, choice, threads, None, &stop, &mut |_, _| {})?;
    Ok((t.elapsed().as_secs_f64(), out.summary.adapter.name))
}

/// Kernel only: sampling + Eq. 5 into records, block by block as a run does.
fn time_kernel(samples: u64, choice: BackendChoice, threads: Option<usize>) -> anyhow::Result<f64> {
    let ov = Overrides {
        samples: Some(samples),
        seed: None,
        backend: Some(choice),
    };
    let study = parse(DEFAULT_STUDY, "embedded default study", &ov)?;
    let spec = crate::run::spec_of(&study)?;
    let (mut backend, _) = crate::engine::Backend::open(choice, threads, &spec.eval.kernels())?;
    let words = spec.eval.record_words();
    let block = crate::run::BLOCK_SAMPLES;
    let mut out = vec![0u32; block as usize * words];
    let t = Instant::now();
    let mut start = 0;
    while start < samples {
        let n = (samples - start).min(block);
        spec.eval.eval(&mut backend, start, n, &mut out[..n as usize * words])?;
        start += n;
    }
    Ok(t.elapsed().as_secs_f64())
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}

/// Run the benchmark and print the table.
pub fn bench_command(a: &BenchArgs) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    let all = rayon::current_num_threads();
    for threads in [1, all] {
        let k = time_kernel(a.samples, BackendChoice::Cpu, Some(threads))?;
        let (s, _) = time_run(a.samples, BackendChoice::Cpu, Some(threads))?;
        for (stage, seconds) in [("kernel", k), ("pipeline", s)] {
            rows.push(BenchRow {
                stage,
                backend: "cpu".into(),
                threads: threads.to_string(),
                device: cpu_model(),
                samples: a.samples,
                seconds,
            });
        }
        if all == 1 {
            break;
        }
    }
    let policy = if a.software_gpu {
        AdapterPolicy::Any
    } else {
        AdapterPolicy::HardwareOnly
    };
    match GpuContext::new(policy) {
        Ok(ctx) => {
            let name = ctx.description().name.clone();
            drop(ctx);
            let k = time_kernel(a.samples, BackendChoice::Gpu, None)?;
            let (s, _) = time_run(a.samples, BackendChoice::Gpu, None)?;
            for (stage, seconds) in [("kernel", k), ("pipeline", s)] {
                rows.push(BenchRow {
                    stage,
                    backend: "gpu".into(),
                    threads: "-".into(),
                    device: name.clone(),
                    samples: a.samples,
                    seconds,
                });
            }
        }
        Err(e) => eprintln!("no GPU row: {e}"),
    }
    println!("{}", table(&rows));
    Ok(())
}

/// The Markdown table, with each rate as a ratio to the first row (same run).
pub fn table(rows: &[BenchRow]) -> String {
    let mut s = String::from(
        "| stage | backend | threads | device | samples | seconds | samples/s | ratio to row 1 |\n|---|---|---|---|---|---|---|---|\n",
    );
    let base = rows.first().map_or(1.0, BenchRow::rate);
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.3} | {:.3e} | {:.2} |\n",
            r.stage,
            r.backend,
            r.threads,
            r.device,
            r.samples,
            r.seconds,
            r.rate(),
            r.rate() / base
        ));
    }
    s
}
