//! `dispersion eval penetration` (f64 model, one row a case) and `dispersion curves penetration`.

use crate::cli::{CurvesArgs, EvalPenetrationArgs};
use crate::error::{InputError, InputProblem};
use crate::model::penetration::curves::{self, Alloy};
use crate::model::penetration::inputs::SPECS;
use crate::model::penetration::{AddedMass, ForceModel, LockingMode, Options, evaluate};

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

/// Output columns after the input columns.
pub const OUTPUT_COLUMNS: &str = "u_p,eps_l,rho_l,B1,B2,p_s,mu,v0,q_t,q_t_over_D,shallow_stop";

/// Evaluate the case file text: every row checked first (line and column in each message),
/// then the output text.
pub fn eval_text(text: &str, source: &str, opts: &Options) -> Result<String, InputError> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let bad = |problems| InputError {
        source_name: source.into(),
        problems,
    };
    let header: Vec<String> = rdr
        .headers()
        .map_err(|e| {
            bad(vec![InputProblem::new(
                "header",
                "(line 1)",
                format!("unreadable CSV: {e}"),
            )])
        })?
        .iter()
        .map(String::from)
        .collect();
    let mut problems = Vec::new();
    for h in &header {
        if !SPECS.iter().any(|s| s.name == h) {
            let names: Vec<&str> = SPECS.iter().map(|s| s.name).collect();
            problems.push(InputProblem::new(
                format!("{source} line 1 column '{h}'"),
                h,
                format!("unknown column; allowed: {}", names.join(", ")),
            ));
        }
    }
    super::eval::duplicate_columns(source, &header, &mut problems);
    let col: Vec<Option<usize>> = SPECS
        .iter()
        .map(|s| header.iter().position(|h| h == s.name))
        .collect();
    for (s, c) in SPECS.iter().zip(&col) {
        if c.is_none() && s.default.is_none() && s.name != "G" {
            problems.push(InputProblem::new(
                format!("{source} line 1"),
                "(header)",
                format!("missing column '{}' ({})", s.name, s.unit),
            ));
        }
    }
    if !problems.is_empty() {
        return Err(bad(problems));
    }
    let mut out = format!("{},{OUTPUT_COLUMNS}\n", header.join(","));
    let mut rows = 0;
    for (i, rec) in rdr.records().enumerate() {
        let line = i + 2;
        let rec = match rec {
            Ok(r) if r.len() == header.len() => r,
            Ok(r) => {
                problems.push(InputProblem::new(
                    format!("{source} line {line}"),
                    format!("{} fields", r.len()),
                    format!("expected {}", header.len()),
                ));
                continue;
            }
            Err(e) => {
                problems.push(InputProblem::new(
                    format!("{source} line {line}"),
                    "(row)",
                    format!("malformed CSV row: {e}"),
                ));
                continue;
            }
        };
        let mut x = Vec::new();
        for (s, c) in SPECS.iter().zip(&col) {
            match (c, s.default) {
                (None, Some(d)) => x.push(d),
                (None, None) => {}
                (Some(c), _) => match rec[*c].parse::<f64>() {
                    Ok(v) if v.is_finite() => {
                        if let Err(allowed) = (s.check)(v) {
                            problems.push(InputProblem::new(
                                format!("{source} line {line} column {}", s.name),
                                v,
                                allowed,
                            ));
                        }
                        x.push(v)
                    }
                    _ => problems.push(InputProblem::new(
                        format!("{source} line {line} column {}", s.name),
                        &rec[*c],
                        "must be a finite number",
                    )),
                },
            }
        }
        if x.len() < 11 || !problems.is_empty() {
            rows += 1;
            continue;
        }
        match evaluate(&crate::model::penetration::inputs::model_inputs(&x), opts) {
            Ok(o) => {
                let vals = [
                    o.u_p.unwrap_or(f64::NAN),
                    o.eps_l,
                    o.rho_l,
                    o.b1,
                    o.b2,
                    o.p_s,
                    o.mu,
                    o.v0,
                    o.q_t,
                    o.q_t_over_d,
                ];
                let nums: Vec<String> = vals.iter().map(f64::to_string).collect();
                out.push_str(&format!(
                    "{},{},{}\n",
                    rec.iter().collect::<Vec<_>>().join(","),
                    nums.join(","),
                    u8::from(o.shallow_stop)
                ));
            }
            Err(e) => problems.push(InputProblem::new(
                format!("{source} line {line}"),
                "(row)",
                e.to_string(),
            )),
        }
        rows += 1;
    }
    if rows == 0 && problems.is_empty() {
        problems.push(InputProblem::new(
            source,
            "(no rows)",
            "at least one case is required",
        ));
    }
    if problems.is_empty() {
        Ok(out)
    } else {
        Err(bad(problems))
    }
}

/// `eval penetration`.
pub fn eval_command(a: &EvalPenetrationArgs) -> anyhow::Result<()> {
    let opts = options(a)?;
    let text = super::read_input(&a.input)?;
    let out = eval_text(&text, &a.input.display().to_string(), &opts)?;
    match &a.output {
        Some(p) => super::write_atomic(p, out.as_bytes())?,
        None => {
            use std::io::Write;
            std::io::stdout().lock().write_all(out.as_bytes())?;
        }
    }
    Ok(())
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
        super::write_atomic(p, curves::curves_csv(&speeds).as_bytes())?;
    }
    if let Some(prefix) = &a.svg {
        for alloy in Alloy::ALL {
            let tag = match alloy {
                Alloy::Al2024T3 => "2024-T3",
                Alloy::Al6061T6 => "6061-T6",
            };
            let path = std::path::PathBuf::from(format!("{}_{tag}.svg", prefix.display()));
            super::write_atomic(&path, curves::curves_svg(alloy, &speeds).as_bytes())?;
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}
