//! The bench's rare-event table: the model evaluations plain Monte Carlo, importance sampling
//! and subset simulation need for the same CoV (10%) of a failure probability of 1e-7, on a
//! study whose failure is one normal input beyond k = 5.1993 sd (`r >= beta1`, exact answer
//! 1e-7). Importance sampling and subset simulation are run; their CoV scales as 1/sqrt(N),
//! Monte Carlo's is the binomial `sqrt((1 - P) / (N P))`.

use crate::engine::BackendChoice;
use crate::run::method::{MethodRequest, run_method};
use crate::run::{Plan, spec_of};
use crate::study::{Overrides, parse};
use std::time::Instant;

/// The probability of the table's study: `Q(k)` with `beta1 = 0.1 k`.
const P: f64 = 1e-7;
const K: f64 = 5.199_337_582_192_816;
/// The CoV the table compares at.
const TARGET_COV: f64 = 0.1;

fn study_text(method: &str) -> String {
    format!(
        "name = \"r beyond {K} sd\"\nmodel = \"dualspin\"\nsamples = 10000\nseed = 11\nmethod = \"{method}\"\n\
         [inputs]\nalpha = 1.5\nbeta1 = {}\nbeta2 = 0.3\nrho = 0.0\nsigma = 0.1\neta = 0.05\n\
         r = {{ dist = \"normal\", mean = 0.0, sd = 0.1 }}\n\
         [limit_state]\nallow_r_outside_unit = true\n[outputs]\nsamples_csv = false\n",
        0.1 * K
    )
}

/// The table, its methods run on `choice` (`threads`).
pub fn rare_table(choice: BackendChoice, threads: Option<usize>) -> anyhow::Result<String> {
    let mut lines = vec![
        format!("Evaluations for a CoV of {:.0}% at P = {P:e} (exact; failure r >= beta1, r ~ N(0, 0.1), beta1 = {:.6}):", 100.0 * TARGET_COV, 0.1 * K),
        String::new(),
        "| method | evaluations run | seconds | estimate | 95% CI | CoV | evaluations for CoV 10% | ratio to MC |".into(),
        "|---|---|---|---|---|---|---|---|".into(),
    ];
    let mc = (1.0 - P) / (P * TARGET_COV * TARGET_COV);
    lines.push(format!("| mc (binomial) | | | | | | {mc:.3e} | 1 |"));
    let ov = Overrides {
        backend: Some(choice),
        ..Overrides::default()
    };
    for method in ["importance", "subset"] {
        let study = parse(&study_text(method), "bench study", &ov)?;
        let spec = spec_of(&study)?;
        let t = Instant::now();
        let mut req = MethodRequest {
            choice,
            threads,
            adapter: None,
            batches: 0..Plan::of(&study, &spec).blocks(),
            resume: None,
            checkpoint: &mut |_| Ok(()),
        };
        let (s, _) = run_method(&study, &spec, &mut req)?;
        let seconds = t.elapsed().as_secs_f64();
        let (p, ci, cov) = match (&s.importance, &s.subset) {
            (Some(i), _) => (i.estimate.probability, i.estimate.ci95, i.estimate.cov),
            (_, Some(r)) => (r.probability, r.ci95, r.cov),
            _ => anyhow::bail!("invariant: the method ran"),
        };
        // FORM's evaluations are a fixed cost; the sampling part scales with (CoV / target)^2.
        let fixed = s.form.as_ref().map_or(0, |f| f.result.evaluations) as f64;
        let needed = fixed + (s.evaluations as f64 - fixed) * (cov / TARGET_COV).powi(2);
        lines.push(format!(
            "| {method} | {} | {seconds:.2} | {p:.4e} | [{:.4e}, {:.4e}] | {cov:.4} | {needed:.3e} | {:.2e} |",
            s.evaluations, ci[0], ci[1], needed / mc
        ));
    }
    Ok(lines.join("\n"))
}
