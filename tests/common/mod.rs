//! Shared helpers of the integration tests: GPU gating, twin parity, the golden cases and small
//! builders.
#![allow(dead_code, reason = "each test binary uses a different subset")]

pub mod golden;
pub mod probe;

use dispersion::engine::{AdapterPolicy, GpuContext, cpu::CpuBackend};
use dispersion::kernels::Kernel;
use dispersion::lanes::{Isa, with_cap};
pub use dispersion::model::dualspin::eom::Groups;

/// The GPU context for twin tests, per `DISPERSION_GPU_TESTS` = require | auto | skip
/// (default: require when `CI` is set, auto otherwise). `None` means "skip", said loudly.
pub fn gpu() -> Option<GpuContext> {
    let mode = std::env::var("DISPERSION_GPU_TESTS").unwrap_or_else(|_| {
        if std::env::var_os("CI").is_some() {
            "require"
        } else {
            "auto"
        }
        .into()
    });
    if mode == "skip" {
        eprintln!("skipped: DISPERSION_GPU_TESTS=skip");
        return None;
    }
    match GpuContext::new(AdapterPolicy::Any) {
        Ok(ctx) => {
            eprintln!("GPU adapter: {:?}", ctx.description());
            Some(ctx)
        }
        Err(e) if mode == "require" => panic!("DISPERSION_GPU_TESTS=require but no GPU: {e}"),
        Err(e) => {
            eprintln!("skipped: no adapter ({e})");
            None
        }
    }
}

/// Run `f` on every CPU lane path this machine has, narrowest first: the scalar twin, AVX2 and
/// AVX-512, up to the CPU's widest (or `DISPERSION_SIMD`'s cap), each forced in turn.
pub fn on_every_isa(mut f: impl FnMut(Isa)) {
    let widest = Isa::active();
    for isa in [Isa::Scalar, Isa::Avx2, Isa::Avx512] {
        if isa <= widest {
            eprintln!("lane path {}", isa.name());
            with_cap(isa, || f(isa));
        }
    }
}

/// Position and values of the first differing word, for diagnosis.
pub fn first_difference(a: &[u32], b: &[u32], words: usize) -> Option<String> {
    let pos = a.iter().zip(b).position(|(x, y)| x != y)?;
    let n_diff = a.iter().zip(b).filter(|(x, y)| x != y).count();
    Some(format!(
        "{n_diff} words differ; first: sample {} word {}: {:#010x} ({}) vs {:#010x} ({})",
        pos / words,
        pos % words,
        a[pos],
        f32::from_bits(a[pos]),
        b[pos],
        f32::from_bits(b[pos])
    ))
}

/// Twin parity of a batch kernel: `n` records from sample `start` on the GPU and on the CPU must be
/// bit-identical. Returns the CPU records, or `None` (having evaluated nothing) without a GPU. On a
/// difference it panics counting the differing words by column (named by `columns`, by index past
/// its end).
pub fn twin_parity(kernel: &dyn Kernel, start: u64, n: u64, columns: &[&str]) -> Option<Vec<u32>> {
    let mut gpu = gpu()?;
    let w = kernel.record_words();
    let mut g = vec![0u32; n as usize * w];
    let t = std::time::Instant::now();
    gpu.eval(kernel, start, n, &mut g).expect("GPU evaluation");
    let gpu_s = t.elapsed().as_secs_f64();
    let mut c = vec![0u32; n as usize * w];
    let t = std::time::Instant::now();
    CpuBackend::new(None).eval(kernel, start, n, &mut c);
    let cpu_s = t.elapsed().as_secs_f64();
    eprintln!(
        "{} {n} samples: GPU {gpu_s:.2} s, CPU {cpu_s:.2} s",
        kernel.name()
    );
    if let Some(d) = first_difference(&g, &c, w) {
        let mut per_word = vec![0usize; w];
        for (gr, cr) in g.chunks_exact(w).zip(c.chunks_exact(w)) {
            for (j, n) in per_word.iter_mut().enumerate() {
                *n += usize::from(gr[j] != cr[j]);
            }
        }
        let counts: Vec<String> = per_word
            .iter()
            .enumerate()
            .filter(|(_, n)| **n > 0)
            .map(|(j, n)| {
                format!(
                    "{}: {n}",
                    columns.get(j).map_or(j.to_string(), |c| c.to_string())
                )
            })
            .collect();
        panic!(
            "kernel {}: {d}; differing words by column: {}",
            kernel.name(),
            counts.join(", ")
        );
    }
    Some(c)
}

/// A sampled physical-form energy-sink kernel (13 dispersed SI inputs), shared by the twin
/// tests of the kernels built on it.
pub fn physical_sink() -> dispersion::kernels::energy_sink::EnergySinkKernel {
    use dispersion::kernels::common::KernelParams;
    use dispersion::kernels::energy_sink::{EnergySinkConsts, EnergySinkKernel, FORM_PHYSICAL_A};
    use dispersion::sampling::dist::Distribution as D;
    let dists = [
        D::Normal {
            mean: 150.0,
            sd: 5.0,
        },
        D::Normal {
            mean: 400.0,
            sd: 10.0,
        },
        D::Normal {
            mean: 250.0,
            sd: 8.0,
        },
        D::Normal {
            mean: 300.0,
            sd: 8.0,
        },
        D::Fixed(600.0),
        D::Fixed(900.0),
        D::Uniform { min: 0.3, max: 0.5 },
        D::Uniform { min: 0.0, max: 0.2 },
        D::LogNormal {
            mu: 12.0,
            sigma: 0.3,
        },
        D::LogNormal {
            mu: 8.0,
            sigma: 0.5,
        },
        D::Normal { mean: 0.0, sd: 0.3 },
        D::Uniform { min: 5.0, max: 8.0 },
        D::Uniform { min: 0.0, max: 1.0 },
    ];
    EnergySinkKernel::new(
        KernelParams::new([1, 0], 0),
        EnergySinkConsts {
            form: FORM_PHYSICAL_A,
            t0: 300.0,
            t_max: 0.0,
            allow_r: 0,
        },
        dists
            .iter()
            .enumerate()
            .map(|(i, d)| d.descriptor(i as u32))
            .collect(),
    )
}

/// Run the `dispersion` binary with `args` to completion.
pub fn dispersion(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_dispersion"))
        .args(args)
        .output()
        .expect("the binary starts")
}

/// The bytes of `path`, written by a run `o` that must have succeeded.
pub fn output_file(o: &std::process::Output, path: &std::path::Path) -> Vec<u8> {
    assert!(
        o.status.success(),
        "{}: {}",
        path.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The samples.csv of study `text` run for `samples` samples on the CPU and on the GPU.
pub fn samples_csv_on_both_backends(text: &str, samples: u64) -> [Vec<u8>; 2] {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("study.toml");
    std::fs::write(&path, text).expect("write study");
    ["cpu", "gpu"].map(|backend| {
        let out = dir.path().join(backend);
        let o = dispersion(&[
            "run",
            path.to_str().expect("utf8"),
            "--samples",
            &samples.to_string(),
            "--backend",
            backend,
            "--samples-csv",
            "true",
            "--out",
            out.to_str().expect("utf8"),
        ]);
        output_file(&o, &out.join("samples.csv"))
    })
}

/// `dispersion run studies/<study>.toml --backend cpu --out OUT` with `extra` arguments, which
/// must succeed.
pub fn run_shipped(study: &str, out: &std::path::Path, extra: &[&str]) {
    let path = format!("{}/studies/{study}.toml", env!("CARGO_MANIFEST_DIR"));
    let out = out.to_str().expect("utf8");
    let mut args = vec!["run", &path, "--backend", "cpu", "--out", out];
    args.extend(extra);
    let o = dispersion(&args);
    assert!(
        o.status.success(),
        "{study}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The shipped study `studies/<name>.toml`.
pub fn shipped_study(name: &str) -> String {
    let path = format!("{}/studies/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A case file of `n` different valid cases of the groups form (`eval`, `simulate --input`).
pub fn groups_cases(n: usize) -> String {
    let mut s = String::from("alpha,beta1,beta2,rho,sigma,eta,r\n");
    for i in 0..n {
        let alpha = 0.9 + 0.013 * (i % 40) as f64;
        let rho = ((i % 9) as f64 - 4.0) * 0.05;
        let sigma = 0.3 + 0.07 * (i % 17) as f64;
        let eta = 0.375 * (1 + i % 6) as f64;
        let r = (i % 5) as f64 / 4.0;
        s += &format!("{alpha},0.8,0.6,{rho},{sigma},{eta},{r}\n");
    }
    s
}

/// summary.json of the run folder `dir` without the fields that record when, how long and by
/// which command line it ran: what must match byte for byte between a run and its resumption or
/// merge.
pub fn summary_without_time(dir: &std::path::Path) -> String {
    let path = dir.join("summary.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut v: serde_json::Value = serde_json::from_str(&text).expect("summary.json parses");
    let o = v.as_object_mut().expect("an object");
    for time_field in ["started_utc", "wall_time_s", "command_line"] {
        assert!(
            o.remove(time_field).is_some(),
            "summary.json has {time_field}"
        );
    }
    serde_json::to_string_pretty(&v).expect("serializes")
}
