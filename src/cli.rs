//! Command-line arguments (clap derive): raw values only; validation happens in the library.

use crate::engine::BackendChoice;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Monte Carlo dispersion analyses of dual-spin coning stability, on GPU or CPU with identical
/// results.
#[derive(Debug, Parser)]
#[command(
    name = "dispersion",
    version,
    about,
    propagate_version = true,
    after_help = "Without a command, runs the embedded default study, as `dispersion run` does."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a study (the embedded default study when no file is given).
    Run(RunArgs),
    /// Evaluate a CSV of cases, one row each.
    Eval {
        #[command(subcommand)]
        model: EvalModel,
    },
    /// Stability chart (Figs. 2-4): region types I-IV over (alpha, rho) for one beta1.
    Chart(ChartArgs),
    /// Curves of a model: `curves penetration` (q_t/D against V, compressible vs incompressible).
    Curves {
        #[command(subcommand)]
        model: CurvesModel,
    },
    /// Throughput of the full pipeline on CPU (1 and all threads) and GPU.
    Bench(BenchArgs),
    /// Print the embedded default study (a starting point for your own).
    DefaultStudy,
    /// Simulate coning trajectories: `simulate dualspin` (one case from flags, or a CSV).
    Simulate {
        #[command(subcommand)]
        model: SimulateModel,
    },
    /// Reproduce the paper's Table 1 (T/T* and P/P*) with the f32 twin on the CPU.
    Table1(Table1Args),
    /// Continue the run in a folder from its last checkpoint (`run --resume` with its study).
    Resume(ResumeArgs),
    /// Merge the shards of one study into the folder one run over the whole study would write.
    Merge(MergeArgs),
    /// Progress of run folders (shards), and the samples no folder covers.
    Status(StatusArgs),
    /// Write a Slurm job array (one task per shard) and the merge job that follows it.
    Slurm(SlurmArgs),
    /// List the GPU adapters `--adapter` can pick.
    Adapters,
    /// Rebuild the reliability report (report.html, report.md) of a run folder.
    Report(ReportArgs),
    /// Print sample I of a run folder, recomputed: samples.csv's header and row, byte for byte.
    Sample(SampleArgs),
}

#[derive(Debug, clap::Args)]
pub struct SampleArgs {
    /// The run folder.
    pub dir: PathBuf,
    /// The sample's index (samples.csv's `index` column).
    #[arg(long, value_parser = parse_count)]
    pub index: u64,
}

#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// The run folder (finished, interrupted, resumed or merged).
    pub dir: PathBuf,
    /// The HTML file to write (default DIR/report.html); report.md and its figures go beside it.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct ResumeArgs {
    /// The run folder.
    pub dir: PathBuf,
    /// Backend, overriding the study's (the results do not change).
    #[arg(long)]
    pub backend: Option<BackendChoice>,
    /// CPU threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Seconds between checkpoints (0: after every block).
    #[arg(long, default_value_t = 30.0, value_name = "SECONDS")]
    pub checkpoint_every: f64,
    /// GPU adapter, by index in `dispersion adapters` or by a part of its name.
    #[arg(long, value_name = "INDEX|NAME")]
    pub adapter: Option<String>,
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The shards' run folders, in any order.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Folder for the merged run.
    #[arg(long)]
    pub out: PathBuf,
    /// Clear a run of another study in `--out` first.
    #[arg(long)]
    pub force: bool,
}

#[derive(Debug, clap::Args)]
pub struct StatusArgs {
    /// Run folders.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct SlurmArgs {
    /// Study file (TOML); the embedded default study when omitted.
    pub study: Option<PathBuf>,
    /// Shards: array tasks 0..N-1.
    #[arg(long)]
    pub shards: u64,
    /// Folder for the scripts, the shards (shard-K/) and the merged run (merged/).
    #[arg(long)]
    pub out: PathBuf,
    /// Override the number of samples.
    #[arg(long, value_parser = parse_count)]
    pub samples: Option<u64>,
    /// Override the seed.
    #[arg(long, value_parser = clap::value_parser!(u64).range(0..=i64::MAX as u64))]
    pub seed: Option<u64>,
    /// Backend of the tasks (default: the study's).
    #[arg(long)]
    pub backend: Option<BackendChoice>,
    /// Slurm partition (`#SBATCH --partition`).
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit of each task (`#SBATCH --time`, e.g. 02:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// GPUs per task (`#SBATCH --gpus-per-task`).
    #[arg(long)]
    pub gpus_per_task: Option<u32>,
    /// CPUs per task (`#SBATCH --cpus-per-task`; also the tasks' `--threads`).
    #[arg(long)]
    pub cpus_per_task: Option<u32>,
    /// Account to charge (`#SBATCH --account`).
    #[arg(long)]
    pub account: Option<String>,
    /// Seconds between the tasks' checkpoints (0: after every block).
    #[arg(long, default_value_t = 30.0, value_name = "SECONDS")]
    pub checkpoint_every: f64,
    /// Further `#SBATCH` options, each given whole (`--sbatch=--qos=long`).
    #[arg(long = "sbatch", value_name = "OPTION")]
    pub sbatch: Vec<String>,
    /// Submit with `sbatch` instead of printing the command.
    #[arg(long)]
    pub submit: bool,
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Study file (TOML); the embedded default study when omitted.
    pub study: Option<PathBuf>,
    /// Output folder for summary.json, samples.csv and study.resolved.toml.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Backend: auto (a real GPU if present, else CPU), cpu, gpu (any adapter); overrides the
    /// study's `backend` (default auto).
    #[arg(long)]
    pub backend: Option<BackendChoice>,
    /// Override the number of samples (an integer; 1e5 and 100_000 are accepted).
    #[arg(long, value_parser = parse_count)]
    pub samples: Option<u64>,
    /// Override the seed, in 0..=9223372036854775807 (the range a study file can hold).
    #[arg(long, value_parser = clap::value_parser!(u64).range(0..=i64::MAX as u64))]
    pub seed: Option<u64>,
    /// CPU threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Write samples.csv (true/false), overriding `outputs.samples_csv`.
    #[arg(long)]
    pub samples_csv: Option<bool>,
    /// Continue the run in `--out` from its last checkpoint (or start it there).
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Clear the run files in `--out` (another study's, or an unfinished run) before starting.
    #[arg(long)]
    pub force: bool,
    /// Run shard K of N (K from 0): the K-th of N runs of whole blocks, for `dispersion merge`.
    #[arg(long, value_name = "K/N", conflicts_with = "range")]
    pub shard: Option<String>,
    /// Run the samples START..END only (global indexes, on block boundaries), for `merge`.
    #[arg(long, value_name = "START..END")]
    pub range: Option<String>,
    /// Seconds between checkpoints (0: after every block).
    #[arg(long, default_value_t = 30.0, value_name = "SECONDS")]
    pub checkpoint_every: f64,
    /// GPU adapter, by index in `dispersion adapters` or by a part of its name.
    #[arg(long, value_name = "INDEX|NAME")]
    pub adapter: Option<String>,
    /// Write no reliability report (report.html, report.md and its figures).
    #[arg(long)]
    pub no_report: bool,
}

impl RunArgs {
    /// `dispersion run` with every default: what `dispersion` alone runs.
    pub fn defaults() -> Self {
        match Cli::parse_from(["dispersion", "run"]).command {
            Some(Command::Run(a)) => a,
            other => panic!("`dispersion run` parses as the run command, not {other:?}"),
        }
    }
}

#[derive(Debug, Subcommand)]
pub enum EvalModel {
    /// Energy-sink quantities (Eqs. 4-8, 27) for each row of a CSV.
    Dualspin(EvalArgs),
    /// Terminal penetration depth for each row of a CSV (f64 model).
    Penetration(EvalPenetrationArgs),
}

#[derive(Debug, clap::Args)]
pub struct EvalPenetrationArgs {
    /// Input CSV: columns D,rho_p,rho,Y,E,Et,C0,S,V with optional C0p,Sp,G (SI units).
    #[arg(long)]
    pub input: PathBuf,
    /// Output CSV (standard output when omitted).
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Locking mode: impedance, rigid, sphere, incompressible, given.
    #[arg(long, default_value = "impedance")]
    pub locking: String,
    /// Locking strain for --locking given, in [0, 1).
    #[arg(long)]
    pub eps_l: Option<f64>,
    /// Force model: projected or cosine.
    #[arg(long, default_value = "projected")]
    pub force: String,
    /// Drop the added-mass term.
    #[arg(long)]
    pub no_added_mass: bool,
}

#[derive(Debug, Subcommand)]
pub enum CurvesModel {
    /// q_t/D against V for steel spheres on Al 2024-T3 and 6061-T6: both theories, the option
    /// variants and the empirical Cour-Palais and Charters-Summers fits.
    Penetration(CurvesArgs),
}

#[derive(Debug, clap::Args)]
pub struct CurvesArgs {
    /// CSV of all curves (both alloys; give --csv, --svg or both).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// SVG file prefix: writes PREFIX_2024-T3.svg and PREFIX_6061-T6.svg.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Speeds lo..hi in m/s (default 500..10000).
    #[arg(long)]
    pub speeds: Option<String>,
    /// Number of speeds.
    #[arg(long, default_value_t = 191)]
    pub points: usize,
}

#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// Input CSV: columns alpha,beta1,beta2,rho,sigma,eta,r[,omega,gamma] or physical
    /// A1,A2 (or I,J),B1,B2,mA,mB,a,b,k,c,s,Omega,r.
    #[arg(long)]
    pub input: PathBuf,
    /// Output CSV (standard output when omitted).
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Backend: cpu, gpu (any adapter) or auto (a real GPU if present, else CPU).
    #[arg(long, default_value = "cpu")]
    pub backend: BackendChoice,
    /// Accept r outside [0, 1].
    #[arg(long)]
    pub allow_r_outside_unit: bool,
}

#[derive(Debug, clap::Args)]
pub struct ChartArgs {
    /// beta1 = B1/J of the chart, in (0, 2).
    #[arg(long)]
    pub beta1: f64,
    /// alpha range lo..hi, lo at least beta1 (default: beta1..2).
    #[arg(long, allow_hyphen_values = true)]
    pub alpha_range: Option<String>,
    /// rho range lo..hi (default: -4..4).
    #[arg(long, allow_hyphen_values = true)]
    pub rho_range: Option<String>,
    /// Grid points along alpha and rho (NxM or N).
    #[arg(long, default_value = "200")]
    pub grid: String,
    /// SVG chart file (give --svg, --csv or both).
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// CSV grid file (alpha,rho,type).
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Samples per measurement.
    #[arg(long, default_value_t = 4_000_000, value_parser = parse_count)]
    pub samples: u64,
    /// Also time the GPU backend on the software driver (slow; real GPUs always run).
    #[arg(long)]
    pub software_gpu: bool,
    /// Time only the GPU rows of the closed-form table (the device check's 1e9-sample runs),
    /// and no other table.
    #[arg(long)]
    pub gpu_only: bool,
    /// Trajectories of the simulated default study per measurement (0 = skip).
    #[arg(long, default_value_t = 512, value_parser = parse_count)]
    pub trajectories: u64,
    /// Timings per closed-form measurement; the table shows the fastest (the least disturbed
    /// by other load on the machine).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
    /// Time only these closed-form studies (repeat the flag for several; default: all).
    #[arg(long = "study", value_parser = ["dualspin", "dualspin-linear", "penetration"])]
    pub studies: Vec<String>,
    /// The GPU's peak f32 rate in TFLOP/s (its data sheet's, e.g. 66.9 for an H100 SXM): the
    /// GPU trajectory row then shows the fraction of it reached (wgpu cannot read it).
    #[arg(long, value_parser = parse_positive)]
    pub gpu_peak_tflops: Option<f64>,
}

#[derive(Debug, Subcommand)]
pub enum SimulateModel {
    /// One coning trajectory through the f32 twin: T (Eq. 5), T_lin, T*_fit, T*_37, P (Eq. 27),
    /// P*, status and steps; or one trajectory per row of a CSV with --input.
    Dualspin(SimulateArgs),
}

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// alpha = I/J, above beta1.
    #[arg(long, allow_negative_numbers = true, required_unless_present = "input")]
    pub alpha: Option<f64>,
    /// beta1 = B1/J, > 0.
    #[arg(long, allow_negative_numbers = true, required_unless_present = "input")]
    pub beta1: Option<f64>,
    /// beta2 = [B2 + M b (a+b)]/J, in (0, 1).
    #[arg(long, allow_negative_numbers = true, required_unless_present = "input")]
    pub beta2: Option<f64>,
    /// rho = s/Omega, the platform spin rate.
    #[arg(long, allow_negative_numbers = true, required_unless_present = "input")]
    pub rho: Option<f64>,
    /// r, the bushing's spin fraction: 0 fixed to the platform, 1 to the rotor; in [0, 1].
    #[arg(long, allow_negative_numbers = true, required_unless_present = "input")]
    pub r: Option<f64>,
    /// sigma = k/(J Omega^2), >= 0.
    #[arg(long, allow_negative_numbers = true, required_unless_present = "input")]
    pub sigma: Option<f64>,
    /// eta = c/(J Omega), >= 0.
    #[arg(long, allow_negative_numbers = true, required_unless_present = "input")]
    pub eta: Option<f64>,
    /// gamma = M a b/J, in [0, beta2 (1 - beta2)).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    pub gamma: f64,
    /// Omega (rad/s): times are then printed in seconds instead of units of 1/Omega.
    #[arg(long, allow_negative_numbers = true)]
    pub omega: Option<f64>,
    /// Most right-hand sides per trajectory (4 per step); a longer run is cut and flagged
    /// `capped`.
    #[arg(long, default_value_t = 800_000, value_parser = parse_count)]
    pub rhs_budget: u64,
    /// The integrator: lawson (integrating-factor RK4, stable at any stiffness) or rk4.
    #[arg(long, default_value = "lawson")]
    pub integrator: String,
    /// Folder for history.csv and history.svg (one case only).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Input CSV, one trajectory per row: alpha,beta1,beta2,rho,sigma,eta,r[,omega,gamma] or the
    /// physical A1,A2 (or I,J),B1,B2,mA,mB,a,b,k,c,s,Omega,r.
    #[arg(long, conflicts_with_all = ["alpha", "beta1", "beta2", "rho", "r", "sigma", "eta", "gamma", "omega", "out"])]
    pub input: Option<PathBuf>,
    /// Output CSV of --input (standard output when omitted).
    #[arg(long, requires = "input")]
    pub output: Option<PathBuf>,
    /// Backend: cpu, gpu (any adapter) or auto (a real GPU if present, else CPU).
    #[arg(long, default_value = "cpu")]
    pub backend: BackendChoice,
}

#[derive(Debug, clap::Args)]
pub struct Table1Args {
    /// Also write the Markdown table to this file.
    #[arg(long)]
    pub markdown: Option<PathBuf>,
}

/// A positive finite number.
fn parse_positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x > 0.0 && x.is_finite() => Ok(x),
        _ => Err(format!("'{text}': must be a positive number")),
    }
}

/// A count: a non-negative integer, also written with `_` separators or in scientific notation
/// (`1e5`, `2.5e6`) when that is a whole number.
pub fn parse_count(text: &str) -> Result<u64, String> {
    let t = text.replace('_', "");
    if let Ok(n) = t.parse::<u64>() {
        return Ok(n);
    }
    match t.parse::<f64>() {
        Ok(x) if x >= 0.0 && x.fract() == 0.0 && x < 2f64.powi(64) => Ok(x as u64),
        _ => Err(format!(
            "'{text}' is not a whole number of at least 0 (e.g. 100000, 100_000 or 1e5)"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::parse_count;

    #[test]
    fn counts_accept_integers_separators_and_whole_scientific_notation() {
        assert_eq!(parse_count("100000"), Ok(100_000));
        assert_eq!(parse_count("100_000"), Ok(100_000));
        assert_eq!(parse_count("1e5"), Ok(100_000));
        assert_eq!(parse_count("2.5E6"), Ok(2_500_000));
        for bad in ["-1", "1.5", "1e-3", "abc", "", "inf", "NaN", "1e30"] {
            assert!(parse_count(bad).is_err(), "'{bad}' must be refused");
        }
    }
}
