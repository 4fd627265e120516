use super::{HistoryPoint, Kept, KeptLimit, ReportInput, build};
use crate::engine::AdapterDescription;
use crate::report::summary::*;
use crate::stats::{Moments, QuantileStore};

/// A summary of 1000 valid samples of one output `x` (the values 1..=1000) and one limit
/// state, `x > 900` (100 failures).
fn summary(interrupted: bool) -> (Summary, Vec<f32>) {
    let values: Vec<f32> = (1..=1000).map(|i| i as f32).collect();
    let store = QuantileStore::from_values(values.clone());
    let m = Moments::from_block(&values, |j| j as u64);
    let summary = Summary {
        study: "test study".into(),
        study_hash: "0123456789abcdef".into(),
        tool_version: "0.0.0".into(),
        run: None,
        rng: "philox".into(),
        statistics: "tiles".into(),
        design: DesignReport {
            design: "mc".into(),
            replicates: 1,
            replicates_done: 1,
            samples_per_replicate: 1000,
            binomial_intervals: true,
            estimates: Vec::new(),
        },
        model: "dualspin".into(),
        form: None,
        seed: 7,
        samples: 1000,
        samples_done: 1000,
        range: None,
        interrupted,
        stopping: StoppingReport {
            reason: StopReason::SampleCeiling,
            samples_done: 1000,
            rule: None,
        },
        backend: "cpu".into(),
        adapter: AdapterDescription {
            name: "rayon".into(),
            device_type: "Cpu".into(),
            backend: "cpu".into(),
            driver: "-".into(),
        },
        slots: Vec::new(),
        valid: 1000,
        invalid: 0,
        invalid_rules: Vec::new(),
        unrealizable: 0,
        unrealizable_rules: Vec::new(),
        counts: Vec::new(),
        limit_states: vec![ProportionReport::new("x_max", "x > 900", 100, 1000, &[])],
        quantile_samples: 1000,
        outputs: vec![OutputStats::new("x", &m, &store, None)],
        t_unit: "s".into(),
        headline: vec!["x".into()],
    };
    (summary, values)
}

fn report_of(summary: &Summary, values: &[f32], phase: &str) -> super::Report {
    let kept = Kept {
        index: &[],
        columns: Vec::new(),
        limits: Vec::new(),
    };
    report_with(summary, values, phase, &kept)
}

fn default_study() -> crate::study::Study {
    use crate::study::{DEFAULT_STUDY, Overrides, parse};
    parse(DEFAULT_STUDY, "default", &Overrides::default()).expect("the default study")
}

fn report_with(summary: &Summary, values: &[f32], phase: &str, kept: &Kept) -> super::Report {
    let history: Vec<HistoryPoint> = (1..=4)
        .map(|b| HistoryPoint {
            samples: 250 * b,
            valid: 250 * b,
            failures: vec![25 * b],
        })
        .collect();
    build(&ReportInput {
        summary,
        study_toml: "name = \"test study\"\n",
        history: &history,
        values: &[values.to_vec()],
        boundaries: &[("x_max".into(), "x".into(), 900.0)],
        kept,
        study: &default_study(),
        run_dir: "out dir",
        phase,
        build_commit: "abc123",
    })
}

#[test]
fn the_verdict_states_the_summary_numbers_in_words_and_in_full() {
    let (s, values) = summary(false);
    let r = report_of(&s, &values, "complete");
    let ls = &s.limit_states[0];
    assert!(
        r.html.contains("P(x &gt; 900) = 0.1000, 95% CI ["),
        "the verdict sentence"
    );
    for v in [ls.p_hat, ls.wilson95[0], ls.wilson95[1], ls.upper95] {
        assert!(
            r.html.contains(&format!("data-value=\"{v:?}\"")),
            "{v} at full precision"
        );
    }
    assert!(
        !r.html.contains("id=\"partial\""),
        "a whole run has no banner"
    );
    assert!(
        r.html.contains("abc123") && r.html.contains("name = &quot;test study&quot;"),
        "provenance"
    );
    assert!(!r.html.contains("<script"), "no script");
}

#[test]
fn an_interrupted_run_says_so_at_the_top() {
    let (s, values) = summary(true);
    let r = report_of(&s, &values, "interrupted");
    let banner = r.html.find("id=\"partial\"").expect("a banner");
    assert!(
        banner < r.html.find("<section").expect("sections"),
        "above the sections"
    );
    assert!(
        r.markdown
            .starts_with("# Reliability report: test study\n\n> **Partial run"),
        "and in report.md"
    );
}

#[test]
fn the_exceedance_of_the_limit_line_is_the_fraction_beyond_it() {
    let (s, values) = summary(false);
    let r = report_of(&s, &values, "complete");
    let (_, svg) = r
        .figures
        .iter()
        .find(|(n, _)| n == "exceedance_x.svg")
        .expect("the exceedance figure");
    assert!(
        svg.contains("P(&gt; limit) = 0.100"),
        "100 of the 1000 values exceed 900"
    );
    let names: Vec<&str> = r.figures.iter().map(|f| f.0.as_str()).collect();
    assert_eq!(
        names,
        [
            "convergence_x_max.svg",
            "histogram_x.svg",
            "exceedance_x.svg"
        ],
        "one figure file per figure"
    );
    for (name, _) in &r.figures {
        assert!(
            r.markdown.contains(&format!("](report_figures/{name})")),
            "report.md shows {name}"
        );
    }
}

#[test]
fn the_markdown_holds_the_pages_tables() {
    let (s, values) = summary(false);
    let r = report_of(&s, &values, "complete");
    let html_rows = r.html.matches("<tr>").count();
    let md_rows = r
        .markdown
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("|---"))
        .count();
    // The HTML's key-value table of provenance has no header row; Markdown needs one.
    assert_eq!(md_rows, html_rows + 1, "one Markdown row per HTML row");
}

/// Kept records of the 1000 samples: input `k` rises with `x`, input `c` is noise; limit state
/// `x > 900` with margin `900 - x`.
#[test]
fn sensitivity_and_cases_come_from_the_kept_records() {
    let (s, values) = summary(false);
    let index: Vec<u64> = (0..1000).collect();
    let k: Vec<f32> = values.iter().map(|x| 1e5 + x).collect();
    let c: Vec<f32> = (0..1000u32)
        .map(|i| (i.wrapping_mul(2_654_435_761) >> 8) as f32)
        .collect();
    let kept = Kept {
        index: &index,
        columns: vec![("k", &k), ("c", &c), ("x", &values)],
        limits: vec![KeptLimit {
            failed: values.iter().map(|&x| x > 900.0).collect(),
            margin: Some((
                "900 - x".into(),
                values.iter().map(|&x| 900.0 - f64::from(x)).collect(),
            )),
        }],
    };
    let r = report_with(&s, &values, "complete", &kept);
    let section = |id: &str, next: &str| {
        let from = r.html.find(&format!("id=\"{id}\"")).expect("the section");
        &r.html[from..from
            + r.html[from..]
                .find(&format!("id=\"{next}\""))
                .expect("next")]
    };
    let sens = section("sensitivity", "cases");
    // k is a monotone function of x: Spearman 1 exactly, -1 with the margin; the inputs' ranks
    // determine the output's, so there is no PRCC.
    assert!(
        sens.contains("data-value=\"-1.0\"") && sens.contains("data-value=\"1.0\""),
        "rank correlation of k with the margin and with x"
    );
    assert!(
        sens.contains("undefined (the inputs determine it)"),
        "no PRCC of a quantity the inputs determine"
    );
    let md = &r.markdown;
    let at = |needle: &str| md.find(needle).unwrap_or_else(|| panic!("{needle}"));
    // Nearest: x = 900 (margin 0) first; most extreme: x = 1000 (margin -100) first.
    assert!(
        at("dispersion sample 'out dir' --index 899")
            < at("dispersion sample 'out dir' --index 999"),
        "nearest the boundary before most extreme"
    );
    assert!(
        r.figures
            .iter()
            .any(|f| f.0 == "sensitivity_margin_of_x_max.svg"),
        "a bar chart of the margin's sensitivity"
    );
    assert!(
        r.figures.iter().any(|f| f.0 == "input_k.svg"),
        "the input's histogram"
    );
}
