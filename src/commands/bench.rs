//! `dispersion bench`: samples per second of the full pipeline (sampling + model + statistics)
//! of the embedded default study, on the CPU with one and all threads and on the GPU.

use crate::cli::BenchArgs;
use crate::engine::{AdapterPolicy, BackendChoice, GpuContext};
use crate::lanes::{Isa, with_cap};
use crate::model::dualspin::sim::{Integrator, RHS_PER_STEP, SimOptions};
use crate::run::{RunRequest, run};
use crate::study::{DEFAULT_STUDY, Overrides, parse};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// The studies timed: the embedded default, its linearized twin and the penetration example.
pub const BENCH_STUDIES: [(&str, &str); 3] = [
    ("dualspin", DEFAULT_STUDY),
    (
        "dualspin-linear",
        include_str!("../../studies/dualspin_linear.toml"),
    ),
    (
        "penetration",
        include_str!("../../studies/penetration_steel_2024.toml"),
    ),
];

/// One row of the table.
pub struct BenchRow {
    /// Which study of [`BENCH_STUDIES`].
    pub study: &'static str,
    /// "kernel" (sampling + model into records) or "pipeline" (+ statistics).
    pub stage: &'static str,
    pub backend: String,
    pub threads: String,
    /// The CPU rows' instruction set (none for the GPU).
    pub isa: Option<Isa>,
    pub device: String,
    pub samples: u64,
    pub seconds: f64,
    /// A GPU pipeline's bytes copied back to the host per sample.
    pub read_back: Option<f64>,
}

impl BenchRow {
    /// Throughput.
    pub fn rate(&self) -> f64 {
        self.samples as f64 / self.seconds
    }
}

fn time_run(
    text: &str,
    samples: u64,
    choice: BackendChoice,
    threads: Option<usize>,
) -> anyhow::Result<(f64, Option<f64>)> {
    let ov = Overrides {
        samples: Some(samples),
        seed: None,
        backend: Some(choice),
        samples_csv: Some(false),
    };
    let study = parse(text, "bench study", &ov)?;
    let stop = AtomicBool::new(false);
    // Warm-up (pipeline build, page faults) outside the timed run.
    let warm = parse(
        text,
        "bench study",
        &Overrides {
            samples: Some(samples.min(1 << 16)),
            ..ov
        },
    )?;
    let spec = crate::run::spec_of(&study)?;
    let whole = |s| RunRequest {
        threads,
        ..RunRequest::whole(s, &spec, choice, &stop)
    };
    run(&warm, &spec, whole(&warm))?;
    let t = Instant::now();
    let out = run(&study, &spec, whole(&study))?;
    let read_back = out.transfers.map(|t| t.bytes as f64 / samples as f64);
    Ok((t.elapsed().as_secs_f64(), read_back))
}

/// Kernel only: sampling + Eq. 5 into records, block by block as a run does (on a GPU the
/// records stay on the device, in submissions of several chunks as the device reduction's).
fn time_kernel(
    text: &str,
    samples: u64,
    choice: BackendChoice,
    threads: Option<usize>,
) -> anyhow::Result<f64> {
    let ov = Overrides {
        samples: Some(samples),
        seed: None,
        backend: Some(choice),
        samples_csv: None,
    };
    let study = parse(text, "bench study", &ov)?;
    let spec = crate::run::spec_of(&study)?;
    let (mut backend, _) =
        crate::engine::Backend::open(choice, threads, &spec.eval.kernels(), &[])?;
    let words = spec.eval.record_words();
    let block = crate::run::BLOCK_SAMPLES;
    let mut out = vec![0u32; block as usize * words];
    let t = Instant::now();
    if let (crate::engine::Backend::Gpu(ctx), Some(k)) = (&mut backend, spec.eval.device_kernel()) {
        ctx.eval_in_place(k, 0, samples)?;
        return Ok(t.elapsed().as_secs_f64());
    }
    let mut start = 0;
    while start < samples {
        let n = (samples - start).min(block);
        spec.eval
            .eval(&mut backend, start, n, &mut out[..n as usize * words])?;
        start += n;
    }
    Ok(t.elapsed().as_secs_f64())
}

/// The instruction sets the CPU rows are timed at: the active one and, on an AVX-512 CPU, AVX2
/// too (the path of the machines without AVX-512), so that their ratio is one run's.
fn isa_rows() -> Vec<Isa> {
    let active = Isa::active();
    let mut isas = vec![active];
    if active > Isa::Avx2 {
        isas.push(Isa::Avx2);
    }
    isas
}

/// What the threads run on, as the OS reports it: logical CPUs, cores and threads per core
/// (a virtual machine's cores may themselves be one host core's SMT threads).
fn topology() -> String {
    let siblings = |cpu: usize| {
        std::fs::read_to_string(format!(
            "/sys/devices/system/cpu/cpu{cpu}/topology/thread_siblings_list"
        ))
        .ok()
        .map(|s| s.trim().to_string())
    };
    let cpus = std::thread::available_parallelism().map_or(1, usize::from);
    let cores: std::collections::BTreeSet<String> = (0..cpus).filter_map(siblings).collect();
    if cores.is_empty() {
        return format!("{cpus} logical CPUs (cores unknown)");
    }
    let per_core = cpus as f64 / cores.len() as f64;
    format!(
        "{cpus} logical CPUs on {} cores ({per_core} per core: {})",
        cores.len(),
        if per_core > 1.0 {
            "the threads beyond one per core are SMT siblings"
        } else {
            "no SMT"
        }
    )
}

/// The CPU's model name and the instruction set its lane code runs.
fn cpu_model() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    format!("{model}, {}", crate::lanes::Isa::active().name())
}

/// Floating-point operations of one RK4 step of the exact model: four right-hand sides of
/// about 600 flops (dualspin.md section 7), an estimate, not a count.
pub const FLOPS_PER_STEP: f64 = 2400.0;

/// A Lawson step: the four right-hand sides, ten 7x7 matrix-vector products (98 flops each) and
/// the update, an estimate.
pub const FLOPS_PER_LAWSON_STEP: f64 = 3500.0;

/// Peak f32 throughput of this CPU for the instruction set in use: cores x clock x operations
/// per cycle (two vector units of 16 lanes with AVX-512, 8 with AVX2, 1 scalar; the kernels
/// issue no fused multiply-adds), from /proc/cpuinfo.
fn cpu_peak_flops(threads: usize) -> Option<f64> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    let mhz: f64 = info
        .lines()
        .find(|l| l.starts_with("cpu MHz"))?
        .split(':')
        .nth(1)?
        .trim()
        .parse()
        .ok()?;
    let per_cycle = match crate::lanes::Isa::active() {
        crate::lanes::Isa::Avx512 => 32.0,
        crate::lanes::Isa::Avx2 => 16.0,
        crate::lanes::Isa::Scalar => 2.0,
    };
    Some(threads as f64 * mhz * 1e6 * per_cycle)
}

/// Trajectories of the simulated default study by `integrator`: (seconds, steps taken, device).
fn time_trajectories(
    n: u64,
    choice: BackendChoice,
    threads: Option<usize>,
    integrator: Integrator,
) -> anyhow::Result<(f64, u64, String)> {
    use crate::kernels::TrajectoryKernel;
    use crate::kernels::coning::{ConingKernel, work_steps};
    use crate::run::sim::{integrate, trajectory_cases};
    let text = include_str!("../../studies/dualspin_sim.toml");
    let ov = Overrides {
        samples: Some(n),
        seed: None,
        backend: Some(choice),
        samples_csv: None,
    };
    let study = parse(text, "dualspin_sim.toml", &ov)?;
    let sink = crate::run::dualspin_kernel(&study);
    let (mut backend, _) = crate::engine::Backend::open(
        choice,
        threads,
        &[&sink],
        &[&crate::kernels::coning::ConingKernel],
    )?;
    let ew = crate::kernels::Kernel::record_words(&sink);
    let ni = sink.dists.len();
    let mut es = vec![0u32; n as usize * ew];
    backend.eval(&sink, 0, n, &mut es)?;
    let opts = SimOptions {
        integrator,
        ..study.sim_options().unwrap_or_default()
    };
    let (_, cases) = trajectory_cases(&es, ew, ni, &opts);
    let inputs: Vec<u32> = cases.iter().flat_map(|c| c.input.to_words()).collect();
    let rw = ConingKernel.record_words();
    let mut rec = vec![0u32; cases.len() * rw];
    let t = Instant::now();
    integrate(&mut backend, &inputs, &mut rec)?;
    let secs = t.elapsed().as_secs_f64();
    let device = match &backend {
        crate::engine::Backend::Cpu(_) => cpu_model(),
        crate::engine::Backend::Gpu(ctx) => ctx.description().name.clone(),
    };
    Ok((secs, rec.chunks_exact(rw).map(work_steps).sum(), device))
}

/// Run the benchmark and print the table.
pub fn bench_command(a: &BenchArgs) -> anyhow::Result<()> {
    let mut rows = Vec::new();
    let all = rayon::current_num_threads();
    let policy = if a.software_gpu {
        AdapterPolicy::Any
    } else {
        AdapterPolicy::HardwareOnly
    };
    let gpu = match GpuContext::new(policy) {
        Ok(ctx) => Some(ctx.description().name.clone()),
        Err(e) => {
            eprintln!("no GPU rows: {e}");
            None
        }
    };
    let chosen = BENCH_STUDIES
        .iter()
        .filter(|(name, _)| a.studies.is_empty() || a.studies.iter().any(|s| s == name));
    for &(study, text) in chosen {
        let mut runs: Vec<(BackendChoice, Option<usize>, String, Isa)> = Vec::new();
        for isa in isa_rows().into_iter().filter(|_| !a.gpu_only) {
            runs.push((BackendChoice::Cpu, Some(1), "1".into(), isa));
            if all > 1 {
                runs.push((BackendChoice::Cpu, Some(all), all.to_string(), isa));
            }
        }
        if gpu.is_some() {
            runs.push((BackendChoice::Gpu, None, "-".into(), Isa::active()));
        }
        for (choice, threads, tname, isa) in runs {
            let device = match (choice, &gpu) {
                (BackendChoice::Gpu, Some(name)) => name.clone(),
                _ => with_cap(isa, cpu_model),
            };
            let (mut k, mut s, mut read_back) = (f64::INFINITY, f64::INFINITY, None);
            for _ in 0..a.repeat {
                with_cap(isa, || -> anyhow::Result<()> {
                    k = k.min(time_kernel(text, a.samples, choice, threads)?);
                    let (secs, bytes) = time_run(text, a.samples, choice, threads)?;
                    s = s.min(secs);
                    read_back = bytes;
                    Ok(())
                })?;
            }
            for (stage, seconds, read_back) in [("kernel", k, None), ("pipeline", s, read_back)] {
                rows.push(BenchRow {
                    study,
                    stage,
                    backend: if choice == BackendChoice::Gpu {
                        "gpu"
                    } else {
                        "cpu"
                    }
                    .into(),
                    threads: tname.clone(),
                    isa: (choice == BackendChoice::Cpu).then_some(isa),
                    device: device.clone(),
                    samples: a.samples,
                    seconds,
                    read_back,
                });
            }
        }
    }
    println!("{}", table(&rows));
    if a.gpu_only {
        return Ok(());
    }
    println!("\n{}\n", scaling_table(&rows, all));
    // The sampling table draws the default study's inputs: only when that study is timed.
    if let Some(k) = rows
        .iter()
        .find(|r| r.study == "dualspin" && r.stage == "kernel" && r.threads == "1")
    {
        println!(
            "\n{}\n",
            super::draw_bench::draw_table(a.samples, 1, a.repeat, k.seconds)?
        );
    }
    // The run store's cost, on the fastest backend timed, for the default study.
    if rows.iter().any(|r| r.study == "dualspin") {
        let (choice, threads) = match gpu {
            Some(_) => (BackendChoice::Gpu, None),
            None => (BackendChoice::Cpu, Some(all)),
        };
        println!(
            "{}\n",
            super::store_bench::store_table(a.samples, choice, threads, a.repeat)?
        );
        println!("{}\n", super::rare_bench::rare_table(choice, threads)?);
    }
    if a.trajectories > 0 {
        trajectory_table(a)
    } else {
        Ok(())
    }
}

/// Trajectories of the simulated default study with each integrator, on the CPU (one thread,
/// all threads, and all threads at AVX2 when the CPU has AVX-512) and the GPU: the speed-up of
/// Lawson's integrator over RK4 is a ratio of two rows of one run.
fn trajectory_table(a: &BenchArgs) -> anyhow::Result<()> {
    let n = a.trajectories;
    let all = rayon::current_num_threads();
    let mut lines = vec![
        "| trajectories | integrator | backend | threads | device | seconds | traj/s | rhs per trajectory | rhs/s | GFLOP/s (est.) | of f32 peak | of 1 thread | of avx512 | lawson / rk4 traj/s |".to_string(),
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|".to_string(),
    ];
    let mut runs: Vec<(BackendChoice, Option<usize>, Isa)> = Vec::new();
    for isa in isa_rows() {
        runs.push((BackendChoice::Cpu, Some(1), isa));
        runs.push((BackendChoice::Cpu, Some(all), isa));
    }
    let policy = if a.software_gpu {
        AdapterPolicy::Any
    } else {
        AdapterPolicy::HardwareOnly
    };
    if GpuContext::new(policy).is_ok() {
        runs.push((BackendChoice::Gpu, None, Isa::active()));
    }
    // The CPU rates by instruction set, threads and integrator, for the ratio columns.
    let mut cpu_rates = std::collections::BTreeMap::new();
    for (choice, threads, isa) in runs {
        let mut lawson_rate = 0.0;
        for integrator in [Integrator::Lawson, Integrator::Rk4] {
            let (secs, steps, device) =
                with_cap(isa, || time_trajectories(n, choice, threads, integrator))?;
            let rhs = RHS_PER_STEP * steps;
            let flops = steps as f64
                * match integrator {
                    Integrator::Lawson => FLOPS_PER_LAWSON_STEP,
                    Integrator::Rk4 => FLOPS_PER_STEP,
                };
            let peak = match choice {
                BackendChoice::Cpu => with_cap(isa, || cpu_peak_flops(threads.unwrap_or(all))),
                _ => a.gpu_peak_tflops.map(|t| t * 1e12),
            }
            .map(|p| format!("{:.1}%", 100.0 * flops / secs / p));
            let rate = n as f64 / secs;
            let (mut scaling, mut of_wide) = (String::new(), String::new());
            if choice == BackendChoice::Cpu {
                let key = |isa, t| (isa, t, integrator.name());
                let t = threads.unwrap_or(all);
                cpu_rates.insert(key(isa, t), rate);
                let ratio =
                    |o: Option<&f64>| o.map_or(String::new(), |o| format!("{:.2}", rate / o));
                if t > 1 {
                    scaling = ratio(cpu_rates.get(&key(isa, 1)));
                }
                if isa < Isa::Avx512 {
                    of_wide = ratio(cpu_rates.get(&key(Isa::Avx512, t)));
                }
            }
            let ratio = match integrator {
                Integrator::Lawson => {
                    lawson_rate = rate;
                    String::new()
                }
                Integrator::Rk4 => format!("{:.2}", lawson_rate / rate),
            };
            lines.push(format!(
                "| {n} | {} | {} | {} | {device} | {secs:.2} | {rate:.1} | {:.3e} | {:.3e} | {:.2} | {} | {scaling} | {of_wide} | {ratio} |",
                integrator.name(),
                if choice == BackendChoice::Gpu { "gpu" } else { "cpu" },
                threads.map_or("-".to_string(), |t| t.to_string()),
                rhs as f64 / n as f64,
                rhs as f64 / secs,
                flops / secs / 1e9,
                peak.unwrap_or_else(|| "-".into())
            ));
        }
    }
    println!("{}\n\n{}", lines.join("\n"), topology());
    Ok(())
}

/// Per study, stage and instruction set of the CPU rows: the all-threads rate over the one-thread
/// rate, and the AVX2 rate over the AVX-512 rate when both were timed; with the topology that
/// explains the first.
fn scaling_table(rows: &[BenchRow], all: usize) -> String {
    let mut s = format!(
        "CPU scaling and instruction sets ({}):\n\n| study | stage | instruction set | 1 thread samples/s | {all} threads samples/s | {all} threads / 1 | of avx512 ({all} threads) |\n|---|---|---|---|---|---|---|\n",
        topology()
    );
    let rate = |r: &BenchRow, isa: Isa, threads: &str| {
        rows.iter()
            .find(|o| {
                (o.study, o.stage, o.isa, o.threads.as_str())
                    == (r.study, r.stage, Some(isa), threads)
            })
            .map(BenchRow::rate)
    };
    for r in rows.iter().filter(|r| r.threads == "1") {
        let Some(isa) = r.isa else { continue };
        let many = rate(r, isa, &all.to_string());
        let wide = (isa != Isa::Avx512)
            .then(|| rate(r, Isa::Avx512, &all.to_string()))
            .flatten();
        let ratio = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => format!("{:.2}", a / b),
            _ => "-".into(),
        };
        s.push_str(&format!(
            "| {} | {} | {} | {:.3e} | {} | {} | {} |\n",
            r.study,
            r.stage,
            isa.name(),
            r.rate(),
            many.map_or("-".into(), |m| format!("{m:.3e}")),
            ratio(many, Some(r.rate())),
            ratio(many, wide)
        ));
    }
    s
}

/// The Markdown table, with each rate as a ratio to the first row (same run).
/// The rows as a table: a pipeline row's rate over its kernel row's (the row before it), and a
/// GPU pipeline's bytes read back per sample.
pub fn table(rows: &[BenchRow]) -> String {
    let mut s = String::from(
        "| study | stage | backend | threads | device | samples | seconds | samples/s | ratio to row 1 | of kernel | read back B/sample |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let base = rows.first().map_or(1.0, BenchRow::rate);
    for (i, r) in rows.iter().enumerate() {
        let of_kernel = match (r.stage, i.checked_sub(1).map(|j| &rows[j])) {
            ("pipeline", Some(k)) if k.stage == "kernel" => format!("{:.2}", r.rate() / k.rate()),
            _ => String::new(),
        };
        let read_back = r.read_back.map_or(String::new(), |b| format!("{b:.4}"));
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:.3} | {:.3e} | {:.2} | {of_kernel} | {read_back} |\n",
            r.study,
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
