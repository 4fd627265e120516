//! `dispersion simulate dualspin`: coning trajectories through the f32 twin kernel `coning`
//! (`kernels::coning`), on the CPU or the GPU with the same bits, measured by the protocol of
//! `docs/dualspin.md` §6 (T*_fit, T*_37, P*) next to the energy-sink predictions (Eq. 5 T and
//! Eq. 27 P, f64 `model::dualspin::energy_sink`).
//!
//! * One case from flags: the results on standard output and, with `--out DIR`, its time
//!   history (`history.csv`, `history.svg`). The history comes from the f64 reference
//!   simulation (`model::dualspin::history`, which follows `sim.rs` step for step), because the
//!   twin keeps no samples; its measures agree with the twin's to about 1e-5.
//! * One case per CSV row (`--input`, parsed by `eval::parse_cases`, groups or physical form):
//!   the input columns followed by `T,T_lin,T_fit,T_37,P,P_star,status,rhs`, written in one
//!   piece. Times are divided by Omega (the `omega` column, 1 by default, or `Omega`), so they
//!   are in units of 1/Omega for groups input and in seconds for physical input, as in
//!   `eval dualspin`.
//!
//! The twin integrates the groups rounded to f32 (its input record); T, P and the f64 history use
//! the groups as given. The difference, about 1e-7 relative, is far below the effects measured.

use super::eval::{Cases, parse_cases};
use crate::cli::SimulateArgs;
use crate::engine::{Backend, BackendChoice};
use crate::error::{InputError, InputProblem};
use crate::kernels::coning::{ConingCase, ConingKernel, Groups32, rec, result_of};
use crate::model::dualspin::energy_sink as es;
use crate::model::dualspin::eom::Groups;
use crate::model::dualspin::history;
use crate::model::dualspin::inputs::{self as ds, Form};
use crate::model::dualspin::outcome::Outcome;
use crate::model::dualspin::sim::Integrator;
use crate::model::dualspin::sim::SimOptions;
use crate::report::cases as report;
use crate::report::history::{TimeUnit, history_csv, history_svg};
use crate::run::sim::integrate;
use crate::sampling::dist::Distribution;
use crate::study::inputs::specs;
use crate::study::{Input, check_dualspin_nominal};
use std::fmt::Write as _;

/// Simulates every case through the f32 twin on the chosen backend. The records, hence the
/// outcomes, are the same bits on either.
pub fn simulate_cases(
    groups: &[Groups],
    opts: &SimOptions,
    choice: BackendChoice,
) -> anyhow::Result<Vec<Outcome>> {
    let cases: Vec<ConingCase> = groups
        .iter()
        .map(|g| ConingCase::new(Groups32::from_f64(g), opts))
        .collect();
    let inputs: Vec<u32> = cases.iter().flat_map(|c| c.input.to_words()).collect();
    let mut records = vec![0u32; cases.len() * rec::WORDS];
    // Trajectory kernels bring no closed-form kernel to self-test: parity is the twin tests' job.
    let (mut backend, note) = Backend::open(choice, None, &[], &[&ConingKernel])?;
    if let Some(note) = note {
        eprintln!("note: {note}");
    }
    integrate(&mut backend, &inputs, &mut records)?;
    Ok(cases
        .iter()
        .zip(records.chunks_exact(rec::WORDS))
        .zip(groups)
        .map(|((c, r), &g)| Outcome {
            groups: g,
            t_eq5: es::time_constant(&g),
            p_eq27: es::period(&g),
            sim: result_of(c, r),
        })
        .collect())
}

/// `simulate dualspin`: one case from flags, or a CSV of cases.
pub fn simulate_command(a: &SimulateArgs) -> anyhow::Result<()> {
    // The rules of a study's `options.rhs_budget` and `options.integrator`.
    if !(4..=4_000_000_000).contains(&a.rhs_budget) {
        return Err(InputError::one(
            "command line",
            InputProblem::new(
                "--rhs-budget",
                a.rhs_budget,
                "must be an integer in 4..=4000000000",
            ),
        )
        .into());
    }
    let Some(integrator) = Integrator::parse(&a.integrator) else {
        return Err(InputError::one(
            "command line",
            InputProblem::new("--integrator", &a.integrator, "must be lawson or rk4"),
        )
        .into());
    };
    let opts = SimOptions {
        rhs_budget: a.rhs_budget,
        integrator,
        ..SimOptions::default()
    };
    match &a.input {
        Some(path) => simulate_batch(a, path, &opts),
        None => simulate_one(a, &opts),
    }
}

/// The flags of one case in the slot order of the groups form, checked by the rules of
/// `study::inputs` (each field, then alpha > beta1 and admissible gamma) and r in
/// [0, 1].
fn groups_from_flags(a: &SimulateArgs) -> Result<(Groups, f64), InputError> {
    // clap enforces presence unless --input is given; a missing value reads as NaN and fails.
    let v = |x: Option<f64>| x.unwrap_or(f64::NAN);
    let x = [
        v(a.alpha),
        v(a.beta1),
        v(a.beta2),
        v(a.rho),
        v(a.sigma),
        v(a.eta),
        v(a.r),
        a.omega.unwrap_or(1.0),
        a.gamma,
    ];
    let mut problems = Vec::new();
    let specs = specs(Form::Groups);
    for (s, &xi) in specs.iter().zip(&x) {
        let verdict = if xi.is_finite() {
            (s.check)(xi)
        } else {
            Err("must be a finite number")
        };
        if let Err(allowed) = verdict {
            problems.push(InputProblem::new(format!("--{}", s.name), xi, allowed));
        }
    }
    if x[6].is_finite() && !(0.0..=1.0).contains(&x[6]) {
        problems.push(InputProblem::new("--r", x[6], "must be in [0, 1]"));
    }
    if problems.is_empty() {
        let inputs: Vec<Input> = specs
            .iter()
            .zip(x)
            .map(|(s, xi)| Input {
                name: s.name,
                unit: s.unit,
                dist: Distribution::Fixed(xi),
            })
            .collect();
        let mut nominal = Vec::new();
        check_dualspin_nominal(Form::Groups, &inputs, None, &mut nominal);
        // Its fields read `inputs.alpha (value)`; on the command line they are flags.
        problems.extend(nominal.into_iter().map(|p| InputProblem {
            field: p.field.replace("inputs.", "--").replace(" (value)", ""),
            ..p
        }));
    }
    if !problems.is_empty() {
        return Err(InputError {
            source_name: "command line".into(),
            problems,
        });
    }
    Ok((ds::groups(Form::Groups, &x), x[7]))
}

/// One case from flags: print the results, write the history with `--out`.
fn simulate_one(a: &SimulateArgs, opts: &SimOptions) -> anyhow::Result<()> {
    let (g, omega) = groups_from_flags(a)?;
    let o = simulate_cases(&[g], opts, a.backend)?[0];
    let unit = if a.omega.is_some() { "s" } else { "1/Omega" };
    let mut text = report::simulate_text(&o, omega, unit);
    if let Some(dir) = &a.out {
        let h = history::record(&o.groups, opts);
        let csv = dir.join("history.csv");
        let svg = dir.join("history.svg");
        crate::store::output::write_atomic(&csv, history_csv(&h, &o.groups).as_bytes())?;
        let time = TimeUnit {
            per_tau: 1.0 / omega,
            seconds: a.omega.is_some(),
        };
        let plot = history_svg(&h, &o.groups, o.sim.t_fit, o.t_eq5, opts.xi0, &time)
            .map_err(|e| anyhow::anyhow!("history plot: {e}"))?;
        crate::store::output::write_atomic(&svg, plot.as_bytes())?;
        let _ = writeln!(
            text,
            "wrote {} and {} (f64 reference simulation)",
            csv.display(),
            svg.display()
        );
    }
    print!("{text}");
    Ok(())
}

/// One case per CSV row; the output in one piece.
fn simulate_batch(
    a: &SimulateArgs,
    path: &std::path::Path,
    opts: &SimOptions,
) -> anyhow::Result<()> {
    let text = super::read_input(path)?;
    let cases = parse_cases(
        &text,
        &path.display().to_string(),
        Some("must be in [0, 1]"),
    )?;
    let rows = rows_f64(&cases);
    let groups: Vec<Groups> = rows.iter().map(|x| ds::groups(cases.form, x)).collect();
    let outcomes = simulate_cases(&groups, opts, a.backend)?;
    let omegas: Vec<f64> = rows.iter().map(|x| ds::rate(cases.form, x)).collect();
    let out = report::simulate_rows(&cases.header, &cases.raw, &outcomes, &omegas);
    match &a.output {
        Some(p) => crate::store::output::write_atomic(p, out.as_bytes())?,
        None => {
            use std::io::Write;
            std::io::stdout().lock().write_all(out.as_bytes())?;
        }
    }
    Ok(())
}

/// The values of every row in slot order, in f64: re-read from the text that `parse_cases` has
/// validated, since `Cases::values` holds them rounded to f32 (the inputs of `eval`'s kernel).
fn rows_f64(cases: &Cases) -> Vec<Vec<f64>> {
    let specs = specs(cases.form);
    let cols: Vec<Option<usize>> = specs
        .iter()
        .map(|s| cases.header.iter().position(|h| h == s.name))
        .collect();
    cases
        .raw
        .iter()
        .map(|row| {
            specs
                .iter()
                .zip(&cols)
                .map(|(s, c)| match c {
                    Some(c) => row[*c].parse().unwrap_or(f64::NAN),
                    None => s.default.unwrap_or(0.0),
                })
                .collect()
        })
        .collect()
}
