//! `dispersion eval penetration` (f64 model, one row a case) and `dispersion curves penetration`.

use super::cases;
use crate::cli::{CurvesArgs, EvalPenetrationArgs};
use crate::error::{InputError, InputProblem};
use crate::model::penetration::curves::Alloy;
use crate::model::penetration::inputs::G_SLOT;
use crate::model::penetration::{AddedMass, ForceModel, LockingMode, Options, evaluate};
use crate::report::cases as report;
use crate::report::curves;
use crate::store::output::PendingOutput;
use crate::study::inputs::PENETRATION_SPECS as SPECS;

/// Options from the flags.
pub fn options(a: &EvalPenetrationArgs) -> Result<Options, InputError> {
    let cl = |p: InputProblem| InputError::one("command line", p);
    let locking = match (a.locking.as_str(), a.eps_l) {
        ("impedance", None) => LockingMode::Impedance,
        ("rigid", None) => LockingMode::Rigid,
        ("sphere", None) => LockingMode::Sphere,
        ("incompressible", None) => LockingMode::Incompressible,
        ("given", Some(e)) if (0.0..1.0).contains(&e) => LockingMode::Given(e),
        ("given", Some(e)) => return Err(cl(InputProblem::new("--eps-l", e, "must be in [0, 1)"))),
        ("given", None) => {
            return Err(cl(InputProblem::new(
                "--eps-l",
                "(missing)",
                "required with --locking given",
            )));
        }
        ("impedance" | "rigid" | "sphere" | "incompressible", Some(e)) => {
            return Err(cl(InputProblem::new(
                "--eps-l",
                e,
                "only used with --locking given",
            )));
        }
        (other, _) => {
            return Err(cl(InputProblem::new(
                "--locking",
                other,
                "choose from impedance, rigid, sphere, incompressible, given",
            )));
        }
    };
    let force = match a.force.as_str() {
        "projected" => ForceModel::Projected,
        "cosine" => ForceModel::Cosine,
        other => {
            return Err(cl(InputProblem::new(
                "--force",
                other,
                "choose from projected, cosine",
            )));
        }
    };
    let added_mass = if a.no_added_mass {
        AddedMass::Neglected
    } else {
        AddedMass::Included
    };
    Ok(Options {
        locking,
        force,
        added_mass,
    })
}

/// Evaluate the case file `input` row by row into `out` (which the caller commits): every row
/// is checked (line and column in each message); once one is bad, the rest are only checked.
pub fn eval_stream<R: std::io::Read>(
    input: R,
    source: &str,
    opts: &Options,
    out: &mut PendingOutput,
) -> anyhow::Result<()> {
    let mut rdr = cases::reader(input);
    let header = cases::read_names(&mut rdr, source)?;
    let specs: Vec<_> = SPECS.iter().collect();
    let col = cases::check_header(source, &header, &specs, "unknown column", |s| {
        s.name == SPECS[G_SLOT].name
    })?;
    out.append(report::output_header(&header, report::PENETRATION_OUTPUTS).as_bytes())?;
    let mut problems = Vec::new();
    let mut row = String::new();
    let rows = cases::for_each_row(&mut rdr, source, &mut problems, |line, rec, problems| {
        let mut x = Vec::new();
        for (s, c) in SPECS.iter().zip(&col) {
            match (c, s.default) {
                (None, Some(d)) => x.push(d),
                (None, None) => {}
                (Some(c), _) => x.extend(cases::cell(
                    source,
                    line,
                    s,
                    &rec[*c],
                    cases::Numbers::Finite,
                    problems,
                )),
            }
        }
        // A bad cell of this row or an earlier one: no more output.
        if !problems.is_empty() {
            return Ok(());
        }
        match evaluate(&crate::model::penetration::inputs::model_inputs(&x), opts) {
            Ok(o) => {
                row.clear();
                report::push_row(&mut row, rec);
                report::push_penetration(&mut row, &o);
                out.append(row.as_bytes())
            }
            Err(e) => {
                problems.push(InputProblem::new(
                    format!("{source} line {line}"),
                    "(row)",
                    e.to_string(),
                ));
                Ok(())
            }
        }
    })?;
    Ok(cases::verdict(source, rows, problems)?)
}

/// `eval penetration`: streaming, with an output that appears only if every row is valid.
pub fn eval_command(a: &EvalPenetrationArgs) -> anyhow::Result<()> {
    let opts = options(a)?;
    let input = super::open_input(&a.input)?;
    let mut out = PendingOutput::create(a.output.as_deref())?;
    eval_stream(input, &a.input.display().to_string(), &opts, &mut out)?;
    out.commit()
}

/// `curves penetration`.
pub fn curves_command(a: &CurvesArgs) -> anyhow::Result<()> {
    let cl = |p: InputProblem| InputError::one("command line", p);
    let (lo, hi) = match &a.speeds {
        Some(s) => super::chart::parse_range("--speeds", s).map_err(cl)?,
        None => (500.0, 10_000.0),
    };
    if !(lo > 0.0 && lo < hi && hi.is_finite()) {
        return Err(cl(InputProblem::new(
            "--speeds",
            format!("{lo}..{hi}"),
            "must satisfy 0 < lo < hi (m/s)",
        ))
        .into());
    }
    if !(2..=100_000).contains(&a.points) {
        return Err(cl(InputProblem::new(
            "--points",
            a.points,
            "must be in 2..=100000",
        ))
        .into());
    }
    if a.csv.is_none() && a.svg.is_none() {
        return Err(cl(InputProblem::new(
            "--csv/--svg",
            "(none)",
            "give at least one output",
        ))
        .into());
    }
    let speeds: Vec<f64> = (0..a.points)
        .map(|i| lo + (hi - lo) * i as f64 / (a.points - 1) as f64)
        .collect();
    if let Some(p) = &a.csv {
        crate::store::output::write_atomic(p, curves::curves_csv(&speeds).as_bytes())?;
    }
    if let Some(prefix) = &a.svg {
        for alloy in Alloy::ALL {
            let tag = match alloy {
                Alloy::Al2024T3 => "2024-T3",
                Alloy::Al6061T6 => "6061-T6",
            };
            let path = std::path::PathBuf::from(format!("{}_{tag}.svg", prefix.display()));
            crate::store::output::write_atomic(
                &path,
                curves::curves_svg(alloy, &speeds).as_bytes(),
            )?;
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}
