//! Section 1, the verdict: each limit state's probability with its intervals and precision, in
//! words and in a table.

use super::ReportInput;
use super::doc::{Block, Cell, Section, Table, grouped, sci};

/// Significant digits of a probability and its interval ends: enough that the ends of a 1%
/// interval print apart.
const DIGITS: usize = 4;

pub fn section(input: &ReportInput) -> Section {
    let s = input.summary;
    let mut blocks = Vec::new();
    for ls in &s.limit_states {
        let interval = if s.design.binomial_intervals {
            format!(
                "95% CI [{}, {}] (Wilson; Clopper-Pearson [{}, {}]; one-sided 95% upper bound {})",
                sci(ls.wilson95[0], DIGITS),
                sci(ls.wilson95[1], DIGITS),
                sci(ls.clopper_pearson95[0], DIGITS),
                sci(ls.clopper_pearson95[1], DIGITS),
                sci(ls.upper95, DIGITS)
            )
        } else {
            match replicate_interval(input, ls.id.as_str()) {
                Some(t) => t,
                None => "no interval: the samples of this design are not independent and \
                         fewer than two replicates were done"
                    .into(),
            }
        };
        blocks.push(Block::Callout(format!(
            "P({}) = {}, {interval}: {} failures in {} valid samples.",
            ls.limit_state,
            sci(ls.p_hat, DIGITS),
            grouped(ls.failures),
            grouped(ls.n)
        )));
    }
    if s.limit_states.is_empty() {
        blocks.push(Block::Para(
            "The study defines no limit state: the report shows its outputs only.".into(),
        ));
    } else {
        blocks.push(Block::Table(table(input)));
        blocks.push(Block::Para(precision_note(input)));
        for ls in s.limit_states.iter().filter(|l| !l.parts.is_empty()) {
            blocks.push(Block::Para(format!(
                "Failure modes of \u{201c}{}\u{201d} (each failure counts under the first that \
                 applies):",
                ls.limit_state
            )));
            blocks.push(Block::Table(Table {
                head: vec!["mode".into(), "failures".into(), "p\u{302}".into()],
                rows: ls
                    .parts
                    .iter()
                    .map(|p| {
                        vec![
                            Cell::text(&p.description),
                            Cell::count(p.failures),
                            Cell::num(p.p_hat, DIGITS),
                        ]
                    })
                    .collect(),
            }));
        }
    }
    blocks.push(Block::Para(validity_note(input)));
    Section {
        id: "verdict",
        title: "Verdict".into(),
        blocks,
    }
}

fn table(input: &ReportInput) -> Table {
    let s = input.summary;
    let binomial = s.design.binomial_intervals;
    let mut head = vec!["limit state", "n", "failures", "p\u{302}"];
    if binomial {
        head.extend([
            "Wilson 95% lower",
            "Wilson 95% upper",
            "Clopper-Pearson 95% lower",
            "Clopper-Pearson 95% upper",
            "one-sided 95% upper",
            "relative half-width",
            "n for 10%",
        ]);
    }
    let rows = s
        .limit_states
        .iter()
        .map(|ls| {
            let mut row = vec![
                Cell::text(format!("{} ({})", ls.limit_state, ls.id)),
                Cell::count(ls.n),
                Cell::count(ls.failures),
                Cell::num(ls.p_hat, DIGITS),
            ];
            if binomial {
                row.extend([
                    Cell::num(ls.wilson95[0], DIGITS),
                    Cell::num(ls.wilson95[1], DIGITS),
                    Cell::num(ls.clopper_pearson95[0], DIGITS),
                    Cell::num(ls.clopper_pearson95[1], DIGITS),
                    Cell::num(ls.upper95, DIGITS),
                    Cell::num(ls.rel_half_width95, 3),
                    ls.samples_for_10pct.map_or(Cell::text("-"), Cell::count),
                ]);
            }
            row
        })
        .collect();
    Table {
        head: head.into_iter().map(String::from).collect(),
        rows,
    }
}

/// The replicates' t interval of a limit state, in words.
fn replicate_interval(input: &ReportInput, id: &str) -> Option<String> {
    let want = format!("p({id})");
    let e = input
        .summary
        .design
        .estimates
        .iter()
        .find(|e| e.estimate == want)?;
    let i = &e.interval;
    Some(format!(
        "95% t interval over {} replicates of the {} design [{}, {}]",
        e.values.len(),
        input.summary.design.design,
        sci(i.interval95[0], DIGITS),
        sci(i.interval95[1], DIGITS)
    ))
}

/// What the relative half-width and the samples for 10% mean.
fn precision_note(input: &ReportInput) -> String {
    if !input.summary.design.binomial_intervals {
        return format!(
            "Binomial intervals are left out: the {} design's samples are not independent; the \
             t intervals over its replicates are the ones to quote.",
            input.summary.design.design
        );
    }
    "The relative half-width is the Wilson interval's half-width over p\u{302}; \u{201c}n for \
     10%\u{201d} is the number of samples that would give a 10% relative half-width (normal \
     approximation at p\u{302}, or at the one-sided upper bound where no failure was seen, \
     when it is a lower bound)."
        .into()
}

/// How invalid samples enter the probabilities.
fn validity_note(input: &ReportInput) -> String {
    let s = input.summary;
    if s.invalid == 0 {
        return format!(
            "Every one of the {} samples was valid: the probabilities are over all of them.",
            grouped(s.samples_done)
        );
    }
    let rules: Vec<String> = s
        .invalid_rules
        .iter()
        .filter(|(_, n)| *n > 0)
        .map(|(rule, n)| format!("{rule}: {}", grouped(*n)))
        .collect();
    format!(
        "{} of the {} samples were invalid ({}) and are left out: each probability is \
         conditional on a valid sample (n = {}).",
        grouped(s.invalid),
        grouped(s.samples_done),
        rules.join("; "),
        grouped(s.valid)
    )
}
