//! `dispersion eval dualspin`: the energy-sink quantities of every row of a CSV, through the
//! same kernel as a study (so `--backend gpu` gives the same bits). The output appears only if
//! every row is valid, and then whole.

use super::cases;
use crate::cli::EvalArgs;
use crate::engine::{Backend, BackendChoice};
use crate::error::{InputError, InputProblem};
use crate::kernels::Kernel;
use crate::kernels::energy_sink::{EnergySinkConsts, EnergySinkKernel};
use crate::model::dualspin::inputs::Form;
use crate::report::cases as report;
use crate::sampling::dist::Distribution;
use crate::store::output::PendingOutput;
use crate::study::inputs::{InputSpec, detect_form, specs};
use crate::study::{Input, check_dualspin_nominal};

/// The parsed cases: form, column names as given, and the slot-ordered values of each row.
pub struct Cases {
    pub form: Form,
    pub header: Vec<String>,
    /// Raw text of each row (echoed to the output as read).
    pub raw: Vec<Vec<String>>,
    /// Slot-ordered f32 values, `n_inputs` per row.
    pub values: Vec<f32>,
}

/// Rows evaluated together: enough for a GPU dispatch to be worth its start-up, and a few MB of
/// memory whatever the length of the file.
pub const CHUNK_ROWS: usize = 65_536;

/// The columns of a case file: its form, its header as given and the column of each input
/// slot; with the rule on r that rows are checked against.
pub struct CaseColumns {
    pub form: Form,
    pub header: Vec<String>,
    specs: Vec<&'static InputSpec>,
    col_of: Vec<Option<usize>>,
    source: String,
    r_rule: Option<&'static str>,
}

impl CaseColumns {
    /// Read and check the header (the names decide the form); `r_rule` as for
    /// [`check_dualspin_nominal`].
    pub fn read<R: std::io::Read>(
        rdr: &mut csv::Reader<R>,
        source: &str,
        r_rule: Option<&'static str>,
    ) -> Result<Self, InputError> {
        let header = cases::read_names(rdr, source)?;
        let form = detect_form(header.iter().map(String::as_str));
        let unknown = format!("unknown column for the {} form", form.name());
        let specs = specs(form);
        let col_of = cases::check_header(source, &header, &specs, &unknown, |_| false)?;
        Ok(Self {
            form,
            header,
            specs,
            col_of,
            source: source.into(),
            r_rule,
        })
    }

    /// Check the row at `line`: every bad cell is a problem with its line and column. A valid
    /// row's slot-ordered values are appended to `values`; returns whether it was valid.
    pub fn parse_row(
        &self,
        line: usize,
        rec: &csv::StringRecord,
        values: &mut Vec<f32>,
        problems: &mut Vec<InputProblem>,
    ) -> bool {
        let source = &self.source;
        let mut inputs = Vec::new();
        let n_before = problems.len();
        for (s, c) in self.specs.iter().zip(&self.col_of) {
            let x = match c {
                None => s.default.unwrap_or(0.0),
                Some(c) => {
                    match cases::cell(source, line, s, &rec[*c], cases::Numbers::F32, problems) {
                        Some(x) => x,
                        None => continue,
                    }
                }
            };
            inputs.push(Input {
                name: s.name,
                unit: s.unit,
                dist: Distribution::Fixed(x),
            });
        }
        if problems.len() == n_before {
            let mut row_problems = Vec::new();
            check_dualspin_nominal(self.form, &inputs, self.r_rule, &mut row_problems);
            for p in row_problems {
                problems.push(InputProblem::new(
                    format!("{source} line {line}: {}", p.field),
                    p.value,
                    &p.allowed,
                ));
            }
        }
        let valid = problems.len() == n_before;
        if valid {
            values.extend(inputs.iter().map(|i| i.dist.mean() as f32));
        }
        valid
    }
}

/// Parse and validate the whole case file text. Every bad cell is reported with line and
/// column; `r_rule` as for [`check_dualspin_nominal`].
pub fn parse_cases(
    text: &str,
    source: &str,
    r_rule: Option<&'static str>,
) -> Result<Cases, InputError> {
    let mut rdr = cases::reader(text.as_bytes());
    let cols = CaseColumns::read(&mut rdr, source, r_rule)?;
    let (mut raw, mut values, mut problems) = (Vec::new(), Vec::new(), Vec::new());
    let Ok(rows) = cases::for_each_row(&mut rdr, source, &mut problems, |line, rec, problems| {
        if cols.parse_row(line, rec, &mut values, problems) {
            raw.push(rec.iter().map(String::from).collect());
        }
        Ok::<(), std::convert::Infallible>(())
    });
    cases::verdict(source, rows, problems)?;
    Ok(Cases {
        form: cols.form,
        header: cols.header,
        raw,
        values,
    })
}

/// The evaluating side of `eval dualspin`: valid rows gathered into chunks, each evaluated and
/// written to the pending output when full.
struct Chunks {
    choice: BackendChoice,
    ec: EnergySinkConsts,
    n_inputs: usize,
    out: PendingOutput,
    /// Opened at the first chunk, whose kernel its self-test runs.
    backend: Option<Backend>,
    /// A backend or output failure ends the evaluating but not the checking, so that bad rows
    /// are still reported first, as when the whole file was read before anything was computed.
    failed: Option<anyhow::Error>,
    rows: Vec<String>,
    values: Vec<f32>,
}

impl Chunks {
    /// Evaluate and write the rows gathered so far (none after a failure), and start afresh.
    fn flush(&mut self) {
        if self.failed.is_none()
            && !self.rows.is_empty()
            && let Err(e) = self.eval_chunk()
        {
            self.failed = Some(e);
        }
        self.discard();
    }

    /// Forget the rows gathered so far (once a row is bad, no output will be written).
    fn discard(&mut self) {
        self.rows.clear();
        self.values.clear();
    }

    fn eval_chunk(&mut self) -> anyhow::Result<()> {
        let values = std::mem::take(&mut self.values);
        let kernel = EnergySinkKernel::batch(self.ec, self.n_inputs, values);
        let backend = match &mut self.backend {
            Some(b) => b,
            None => {
                let (b, note) = Backend::open(self.choice, None, &[&kernel], &[])?;
                if let Some(note) = note {
                    eprintln!("note: {note}");
                }
                self.backend.insert(b)
            }
        };
        let words = kernel.record_words();
        let mut records = vec![0u32; self.rows.len() * words];
        backend.eval(&kernel, 0, self.rows.len() as u64, &mut records)?;
        let text = report::dualspin_rows(&self.rows, &records, words, self.n_inputs);
        self.out.append(text.as_bytes())
    }
}

/// `eval dualspin`, streaming: the file is read once, row by row; chunks of valid rows are
/// evaluated and written to a pending output as they come, which is put in place only if every
/// row of the file is valid. Memory is that of a chunk, whatever the length of the file.
pub fn eval_dualspin(args: &EvalArgs) -> anyhow::Result<()> {
    let source = args.input.display().to_string();
    let mut rdr = cases::reader(super::open_input(&args.input)?);
    let r_rule = (!args.allow_r_outside_unit)
        .then_some("must be in [0, 1] (pass --allow-r-outside-unit to explore beyond)");
    let cols = CaseColumns::read(&mut rdr, &source, r_rule)?;
    let mut out = PendingOutput::create(args.output.as_deref())?;
    out.append(report::dualspin_header(&cols.header).as_bytes())?;
    let mut chunks = Chunks {
        choice: args.backend,
        ec: EnergySinkConsts {
            form: cols.form.code(),
            t0: 0.0,
            t_max: 0.0,
            allow_r: u32::from(args.allow_r_outside_unit),
        },
        n_inputs: specs(cols.form).len(),
        out,
        backend: None,
        failed: None,
        rows: Vec::with_capacity(CHUNK_ROWS),
        values: Vec::new(),
    };
    let mut problems = Vec::new();
    let Ok(rows) = cases::for_each_row(&mut rdr, &source, &mut problems, |line, rec, problems| {
        if cols.parse_row(line, rec, &mut chunks.values, problems) && problems.is_empty() {
            let mut row = String::new();
            report::push_row(&mut row, rec);
            chunks.rows.push(row);
            if chunks.rows.len() == CHUNK_ROWS {
                chunks.flush();
            }
        } else {
            chunks.discard();
        }
        Ok::<(), std::convert::Infallible>(())
    });
    chunks.flush();
    cases::verdict(&source, rows, problems)?;
    match chunks.failed {
        Some(e) => Err(e),
        None => chunks.out.commit(),
    }
}
