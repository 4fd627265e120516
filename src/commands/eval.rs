//! `dispersion eval dualspin`: the energy-sink quantities of every row of a CSV, through the
//! same kernel as a study (so `--backend gpu` gives the same bits). All rows are read and
//! checked before anything is computed, and the output is written in one piece.

use crate::cli::EvalArgs;
use crate::engine::{Backend, Kernel};
use crate::error::{InputError, InputProblem};
use crate::kernels::energy_sink::{EnergySinkConsts, EnergySinkKernel, N_OUTPUTS, flags};
use crate::model::dualspin::inputs::{self as ds, Form};
use crate::sampling::dist::Distribution;
use crate::study::Input;

/// The parsed cases: form, column names as given, and the slot-ordered values of each row.
pub struct Cases {
    pub form: Form,
    pub header: Vec<String>,
    /// Raw text of each row (echoed to the output as read).
    pub raw: Vec<Vec<String>>,
    /// Slot-ordered f32 values, `n_inputs` per row.
    pub values: Vec<f32>,
}

/// A problem for every header name seen before in the header (a second value of one input
/// would be silently ignored).
pub fn duplicate_columns(source: &str, header: &[String], problems: &mut Vec<InputProblem>) {
    for (i, h) in header.iter().enumerate() {
        if header[..i].contains(h) {
            problems.push(InputProblem::new(
                format!("{source} line 1 column '{h}'"),
                h,
                "duplicate column: each input may appear once",
            ));
        }
    }
}

/// Parse and validate the case file text. Every bad cell is reported with line and column;
/// `r_rule` as for [`ds::check_nominal`].
pub fn parse_cases(text: &str, source: &str, r_rule: Option<&str>) -> Result<Cases, InputError> {
    let err = |p: InputProblem| InputError::one(source, p);
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = rdr
        .headers()
        .map_err(|e| {
            err(InputProblem::new(
                "header",
                "(line 1)",
                format!("unreadable CSV: {e}"),
            ))
        })?
        .iter()
        .map(String::from)
        .collect();
    let form = ds::detect_form(header.iter().map(String::as_str));
    let specs = ds::specs(form);
    let mut problems = Vec::new();
    for h in &header {
        if !specs.iter().any(|s| s.name == h) {
            let names: Vec<&str> = specs.iter().map(|s| s.name).collect();
            problems.push(InputProblem::new(
                format!("{source} line 1 column '{h}'"),
                h,
                format!(
                    "unknown column for the {} form; allowed: {}",
                    form.name(),
                    names.join(", ")
                ),
            ));
        }
    }
    duplicate_columns(source, &header, &mut problems);
    let col_of: Vec<Option<usize>> = specs
        .iter()
        .map(|s| header.iter().position(|h| h == s.name))
        .collect();
    for (s, c) in specs.iter().zip(&col_of) {
        if c.is_none() && s.default.is_none() {
            problems.push(InputProblem::new(
                format!("{source} line 1"),
                "(header)",
                format!("missing column '{}' ({})", s.name, s.unit),
            ));
        }
    }
    if !problems.is_empty() {
        return Err(InputError {
            source_name: source.into(),
            problems,
        });
    }
    let mut raw = Vec::new();
    let mut values = Vec::new();
    for (row_i, rec) in rdr.records().enumerate() {
        let line = row_i + 2;
        let rec = match rec {
            Ok(r) => r,
            Err(e) => {
                problems.push(InputProblem::new(
                    format!("{source} line {line}"),
                    "(row)",
                    format!("malformed CSV row: {e}"),
                ));
                continue;
            }
        };
        if rec.len() != header.len() {
            problems.push(InputProblem::new(
                format!("{source} line {line}"),
                format!("{} fields", rec.len()),
                format!("expected {} fields as in the header", header.len()),
            ));
            continue;
        }
        let mut inputs = Vec::new();
        let n_before = problems.len();
        for (s, c) in specs.iter().zip(&col_of) {
            let x = match c {
                None => s.default.unwrap_or(0.0),
                Some(c) => match rec[*c].parse::<f64>() {
                    Ok(x) if crate::error::within_f32(x) => x,
                    parsed => {
                        let rule = if parsed.is_ok_and(f64::is_finite) {
                            crate::error::F32_RANGE_RULE
                        } else {
                            "must be a finite number"
                        };
                        problems.push(InputProblem::new(
                            format!("{source} line {line} column {}", s.name),
                            &rec[*c],
                            rule,
                        ));
                        continue;
                    }
                },
            };
            if let Err(allowed) = (s.check)(x) {
                problems.push(InputProblem::new(
                    format!("{source} line {line} column {}", s.name),
                    x,
                    allowed,
                ));
            }
            inputs.push(Input {
                name: s.name,
                unit: s.unit,
                dist: Distribution::Fixed(x),
            });
        }
        if problems.len() == n_before {
            let mut row_problems = Vec::new();
            ds::check_nominal(form, &inputs, r_rule, &mut row_problems);
            for p in row_problems {
                problems.push(InputProblem::new(
                    format!("{source} line {line}: {}", p.field),
                    p.value,
                    &p.allowed,
                ));
            }
        }
        values.extend(inputs.iter().map(|i| i.dist.mean() as f32));
        raw.push(rec.iter().map(String::from).collect());
    }
    if raw.is_empty() && problems.is_empty() {
        problems.push(InputProblem::new(
            source,
            "(no rows)",
            "at least one case is required",
        ));
    }
    if problems.is_empty() {
        Ok(Cases {
            form,
            header,
            raw,
            values,
        })
    } else {
        Err(InputError {
            source_name: source.into(),
            problems,
        })
    }
}

/// The output CSV text of evaluated cases: the input columns, then
/// `lambda,Lambda,T,T_abs_min,P,stable,unrealizable`.
pub fn render(cases: &Cases, records: &[u32], words: usize) -> String {
    let n = ds::specs(cases.form).len();
    let mut s = cases.header.join(",");
    s.push_str(",lambda,Lambda,T,T_abs_min,P,stable,unrealizable\n");
    for (row, rec) in cases.raw.iter().zip(records.chunks_exact(words)) {
        s.push_str(&row.join(","));
        // lambda, Lambda at outputs 8, 9; T 11 (unit of 1/Omega or seconds), |T|min 12, P 13.
        for o in [8usize, 9, 11, 12, 13] {
            s.push(',');
            crate::report::push_f32(&mut s, f32::from_bits(rec[n + o]));
        }
        let fl = rec[n + N_OUTPUTS - 1];
        s.push_str(&format!(
            ",{},{}\n",
            u8::from(fl & flags::STABLE != 0),
            fl >> flags::UNREALIZABLE_SHIFT
        ));
    }
    s
}

/// `eval dualspin`.
pub fn eval_dualspin(args: &EvalArgs) -> anyhow::Result<()> {
    let text = super::read_input(&args.input)?;
    let r_rule = (!args.allow_r_outside_unit)
        .then_some("must be in [0, 1] (pass --allow-r-outside-unit to explore beyond)");
    let cases = parse_cases(&text, &args.input.display().to_string(), r_rule)?;
    let n = ds::specs(cases.form).len();
    let ec = EnergySinkConsts {
        form: cases.form.code(),
        t0: 0.0,
        t_max: 0.0,
        allow_r: u32::from(args.allow_r_outside_unit),
    };
    let kernel = EnergySinkKernel::batch(ec, n, cases.values.clone());
    let (mut backend, note) = Backend::open(args.backend, None, &[&kernel], &[])?;
    if let Some(note) = note {
        eprintln!("note: {note}");
    }
    let rows = cases.raw.len() as u64;
    let words = kernel.record_words();
    let mut records = vec![0u32; rows as usize * words];
    backend.eval(&kernel, 0, rows, &mut records)?;
    let out = render(&cases, &records, words);
    match &args.output {
        Some(p) => super::write_atomic(p, out.as_bytes())?,
        None => {
            use std::io::Write;
            std::io::stdout().lock().write_all(out.as_bytes())?;
        }
    }
    Ok(())
}
