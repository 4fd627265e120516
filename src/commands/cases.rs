//! Case files (CSV, one case a row) read as a stream: the header is checked against the model's
//! inputs, then the rows are handed over one at a time, so that a command holds a row (or a
//! chunk of rows), never the file.

use crate::error::{F32_RANGE_RULE, InputError, InputProblem, within_f32};
use crate::study::inputs::InputSpec;
use std::io::Read;

/// A case file's CSV reader: the fields trimmed of surrounding whitespace.
pub fn reader<R: Read>(input: R) -> csv::Reader<R> {
    csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(input)
}

/// Read the header: the column names as given.
pub fn read_names<R: Read>(
    rdr: &mut csv::Reader<R>,
    source: &str,
) -> Result<Vec<String>, InputError> {
    Ok(rdr
        .headers()
        .map_err(|e| {
            InputError::one(
                source,
                InputProblem::new("header", "(line 1)", format!("unreadable CSV: {e}")),
            )
        })?
        .iter()
        .map(String::from)
        .collect())
}

/// Check the header `names` against `specs`, reporting every problem of line 1 at once: an
/// unknown column (`unknown` says for what; the allowed names follow), a duplicate one (its
/// second value would be silently ignored), and a missing input that has no default and is not
/// `optional`. Returns the column of each input, in slot order.
pub fn check_header(
    source: &str,
    names: &[String],
    specs: &[&InputSpec],
    unknown: &str,
    optional: impl Fn(&InputSpec) -> bool,
) -> Result<Vec<Option<usize>>, InputError> {
    let mut problems = Vec::new();
    let allowed: Vec<&str> = specs.iter().map(|s| s.name).collect();
    for h in names.iter().filter(|h| !allowed.contains(&h.as_str())) {
        problems.push(InputProblem::new(
            format!("{source} line 1 column '{h}'"),
            h,
            format!("{unknown}; allowed: {}", allowed.join(", ")),
        ));
    }
    for (i, h) in names.iter().enumerate() {
        if names[..i].contains(h) {
            problems.push(InputProblem::new(
                format!("{source} line 1 column '{h}'"),
                h,
                "duplicate column: each input may appear once",
            ));
        }
    }
    let col_of: Vec<Option<usize>> = specs
        .iter()
        .map(|s| names.iter().position(|h| h == s.name))
        .collect();
    for (s, c) in specs.iter().zip(&col_of) {
        if c.is_none() && s.default.is_none() && !optional(s) {
            problems.push(InputProblem::new(
                format!("{source} line 1"),
                "(header)",
                format!("missing column '{}' ({})", s.name, s.unit),
            ));
        }
    }
    if problems.is_empty() {
        Ok(col_of)
    } else {
        Err(InputError {
            source_name: source.into(),
            problems,
        })
    }
}

/// The numbers an input cell may hold: any finite one (an f64 model), or one the f32 kernels
/// take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Numbers {
    Finite,
    F32,
}

/// The value of input `spec`'s cell `text` on `line`. A cell that is no number of `numbers` is
/// a problem and gives `None`; a number that breaks the input's rule is a problem too, but its
/// value is still given, so the row's other checks go on.
pub fn cell(
    source: &str,
    line: usize,
    spec: &InputSpec,
    text: &str,
    numbers: Numbers,
    problems: &mut Vec<InputProblem>,
) -> Option<f64> {
    let field = || format!("{source} line {line} column {}", spec.name);
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && (numbers == Numbers::Finite || within_f32(x)) => {
            if let Err(allowed) = (spec.check)(x) {
                problems.push(InputProblem::new(field(), x, allowed));
            }
            Some(x)
        }
        parsed => {
            let rule = if parsed.is_ok_and(f64::is_finite) {
                F32_RANGE_RULE
            } else {
                "must be a finite number"
            };
            problems.push(InputProblem::new(field(), text, rule));
            None
        }
    }
}

/// Hand every row after the header to `each(line, record, problems)`, in order; a malformed
/// row (not UTF-8, bad quoting, or another number of fields than the header) is a problem
/// naming its line instead, and a read error ends the file with one. Returns the number of rows. The record is reused from row to row.
pub fn for_each_row<R: Read, E>(
    rdr: &mut csv::Reader<R>,
    source: &str,
    problems: &mut Vec<InputProblem>,
    mut each: impl FnMut(usize, &csv::StringRecord, &mut Vec<InputProblem>) -> Result<(), E>,
) -> Result<usize, E> {
    let mut rec = csv::StringRecord::new();
    let mut rows = 0;
    loop {
        let line = rows + 2;
        match rdr.read_record(&mut rec) {
            Ok(false) => return Ok(rows),
            Ok(true) => each(line, &rec, problems)?,
            // A failing read would fail again: stop at the first.
            Err(e) if matches!(e.kind(), csv::ErrorKind::Io(_)) => {
                problems.push(InputProblem::new(
                    format!("{source} line {line}"),
                    "(file)",
                    format!("cannot be read: {e}"),
                ));
                return Ok(rows);
            }
            Err(e) => problems.push(InputProblem::new(
                format!("{source} line {line}"),
                "(row)",
                format!("malformed CSV row: {e}"),
            )),
        }
        rows += 1;
    }
}

/// The verdict on a whole file: every problem found, or one for a file without rows.
pub fn verdict(
    source: &str,
    rows: usize,
    mut problems: Vec<InputProblem>,
) -> Result<(), InputError> {
    if rows == 0 && problems.is_empty() {
        problems.push(InputProblem::new(
            source,
            "(no rows)",
            "at least one case is required",
        ));
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(InputError {
            source_name: source.into(),
            problems,
        })
    }
}
