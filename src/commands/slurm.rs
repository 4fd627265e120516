//! `dispersion slurm`: a study as a Slurm job array, one array task per shard, each resuming
//! its own folder when requeued, and a merge job that runs once every task has succeeded.

use crate::cli::SlurmArgs;
use crate::error::{InputError, InputProblem};
use crate::run::{Plan, spec_of};
use crate::study::{DEFAULT_STUDY, Overrides, parse};
use anyhow::Context;
use std::fmt::Write as _;
use std::path::Path;

/// Write the scripts (and, with `--submit`, submit them); returns the exit code.
pub fn slurm_command(args: &SlurmArgs) -> anyhow::Result<i32> {
    let (text, source) = match &args.study {
        Some(p) => (super::read_input(p)?, p.display().to_string()),
        None => (DEFAULT_STUDY.to_string(), "embedded default study".into()),
    };
    let ov = Overrides {
        samples: args.samples,
        seed: args.seed,
        backend: args.backend,
        samples_csv: None,
    };
    super::run::checkpoint_interval(args.checkpoint_every)?;
    let study = parse(&text, &source, &ov)?;
    let plan = Plan::of(&study, &spec_of(&study)?);
    if args.shards == 0 || args.shards > plan.blocks() {
        return Err(InputError::one(
            "command line",
            InputProblem::new(
                "--shards",
                args.shards,
                format!(
                    "must be in 1..={} (the study's blocks of {} samples)",
                    plan.blocks(),
                    plan.block
                ),
            ),
        )
        .into());
    }
    std::fs::create_dir_all(args.out.join("logs"))
        .with_context(|| format!("creating '{}'", args.out.display()))?;
    let dir = std::fs::canonicalize(&args.out)?;
    let exe = std::env::current_exe().context("finding this program's path")?;
    let write = |name: &str, text: &str| -> anyhow::Result<()> {
        let path = dir.join(name);
        crate::store::output::write_atomic(&path, text.as_bytes())?;
        set_executable(&path)
    };
    // The tasks run the resolved study, so that every shard runs the same one.
    crate::store::output::write_atomic(&dir.join("study.toml"), study.resolved_toml().as_bytes())?;
    write("array.sh", &array_script(args, study.name(), &dir, &exe))?;
    write("merge.sh", &merge_script(args, study.name(), &dir, &exe))?;
    write("submit.sh", &submit_script(&dir))?;
    let submit = dir.join("submit.sh");
    if args.submit {
        let status = std::process::Command::new("bash")
            .arg(&submit)
            .status()
            .context("running sbatch (is Slurm installed?)")?;
        anyhow::ensure!(status.success(), "submitting failed: {status}");
    } else {
        println!(
            "wrote {} (array of {} tasks), {} and {}\nsubmit with:\n  bash {}\nwhich runs:\n  \
             jobid=$(sbatch --parsable {}) && sbatch --dependency=afterok:${{jobid%%;*}} {}",
            dir.join("array.sh").display(),
            args.shards,
            dir.join("merge.sh").display(),
            submit.display(),
            q(&submit),
            q(&dir.join("array.sh")),
            q(&dir.join("merge.sh")),
        );
    }
    Ok(0)
}

/// The `#SBATCH` lines both jobs share.
fn common_options(args: &SlurmArgs, out: &mut String) {
    let mut opt = |line: String| {
        let _ = writeln!(out, "#SBATCH {line}");
    };
    if let Some(p) = &args.partition {
        opt(format!("--partition={p}"));
    }
    if let Some(t) = &args.time {
        opt(format!("--time={t}"));
    }
    if let Some(a) = &args.account {
        opt(format!("--account={a}"));
    }
    for extra in &args.sbatch {
        opt(extra.clone());
    }
}

fn array_script(args: &SlurmArgs, name: &str, dir: &Path, exe: &Path) -> String {
    let n = args.shards;
    let mut s = String::from("#!/bin/bash\n");
    let _ = writeln!(s, "#SBATCH --job-name={}", job_name(name));
    let _ = writeln!(s, "#SBATCH --array=0-{}", n - 1);
    // A requeued task (node failure, preemption, `scontrol requeue`) resumes its checkpoint.
    s.push_str("#SBATCH --requeue\n#SBATCH --open-mode=append\n");
    let _ = writeln!(s, "#SBATCH --output={}/logs/shard-%a.log", dir.display());
    common_options(args, &mut s);
    if let Some(g) = args.gpus_per_task {
        let _ = writeln!(s, "#SBATCH --gpus-per-task={g}");
    }
    if let Some(c) = args.cpus_per_task {
        let _ = writeln!(s, "#SBATCH --cpus-per-task={c}");
    }
    s.push_str("set -euo pipefail\n");
    let _ = write!(
        s,
        "exec {} run {} --shard \"${{SLURM_ARRAY_TASK_ID}}/{n}\" --out {}/shard-\"${{SLURM_ARRAY_TASK_ID}}\" --resume",
        q(exe),
        q(&dir.join("study.toml")),
        q(dir)
    );
    if args.cpus_per_task.is_some() {
        s.push_str(" --threads \"${SLURM_CPUS_PER_TASK}\"");
    }
    let _ = write!(s, " --checkpoint-every {}", args.checkpoint_every);
    s.push('\n');
    s
}

fn merge_script(args: &SlurmArgs, name: &str, dir: &Path, exe: &Path) -> String {
    let mut s = String::from("#!/bin/bash\n");
    let _ = writeln!(s, "#SBATCH --job-name={}-merge", job_name(name));
    let _ = writeln!(s, "#SBATCH --output={}/logs/merge.log", dir.display());
    common_options(args, &mut s);
    s.push_str("set -euo pipefail\n");
    let shards: Vec<String> = (0..args.shards)
        .map(|k| q(&dir.join(format!("shard-{k}"))))
        .collect();
    let _ = writeln!(
        s,
        "exec {} merge {} --out {}",
        q(exe),
        shards.join(" "),
        q(&dir.join("merged"))
    );
    s
}

fn submit_script(dir: &Path) -> String {
    format!(
        "#!/bin/bash\n# Submit the array, then the merge that waits for all of its tasks to succeed.\n\
         set -euo pipefail\n\
         array=$(sbatch --parsable {})\n\
         array=${{array%%;*}}\n\
         merge=$(sbatch --parsable --dependency=afterok:\"$array\" {})\n\
         echo \"array job $array, merge job ${{merge%%;*}}\"\n",
        q(&dir.join("array.sh")),
        q(&dir.join("merge.sh"))
    )
}

/// `dispersion-` and the study's name as a job name: letters, digits, `.`, `_` and `-` (a
/// space would end the `#SBATCH` line), at most 40 characters.
fn job_name(study: &str) -> String {
    let name: String = format!("dispersion-{study}")
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._-".contains(c) {
                c
            } else {
                '-'
            }
        })
        .take(40)
        .collect();
    name.trim_end_matches('-').to_string()
}

/// `path` quoted for the shell.
fn q(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', "'\\''"))
}

#[cfg(unix)]
fn set_executable(path: &Path) -> anyhow::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
        .with_context(|| format!("making '{}' executable", path.display()))
}

#[cfg(not(unix))]
fn set_executable(_: &Path) -> anyhow::Result<()> {
    Ok(())
}
