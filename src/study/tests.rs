//! Study parsing and validation: the default study, every class of bad input, messages.

use super::*;
use crate::error::InputError;
use crate::model::dualspin::sim::Integrator;

fn parse_str(s: &str) -> Result<Study, InputError> {
    parse(s, "test.toml", &Overrides::default())
}

const GROUPS: &str = r#"
name = "groups"
samples = 1000
seed = 5
[inputs]
alpha = 0.9
beta1 = 0.8
beta2 = 0.6
rho = 0.0
sigma = 3.0
eta = 3.75
r = { dist = "uniform", min = 0.0, max = 1.0 }
"#;

fn problems(s: &str) -> Vec<String> {
    parse_str(s)
        .expect_err("must be rejected")
        .problems
        .iter()
        .map(|p| p.to_string())
        .collect()
}

fn assert_problem(s: &str, needle: &str) {
    let ps = problems(s);
    assert!(
        ps.iter().any(|p| p.contains(needle)),
        "expected a problem containing '{needle}', got {ps:?}"
    );
}

#[test]
fn default_study_is_valid_and_physical() {
    let s = parse(DEFAULT_STUDY, "default", &Overrides::default()).expect("default study parses");
    assert_eq!(s.form, Form::PhysicalA, "A1/A2 form");
    assert_eq!(s.inputs.len(), 13, "all physical inputs");
    assert_eq!(s.inputs[0].name, "A1", "slot 0");
    assert_eq!(s.inputs[12].name, "r", "slot 12");
    assert_eq!(s.limit_state.t_max, Some(60.0), "t_max");
}

#[test]
fn groups_study_fills_defaults_and_resolves() {
    let s = parse_str(GROUPS).expect("valid");
    assert_eq!(s.form, Form::Groups, "groups form");
    assert_eq!(
        s.inputs[7].dist,
        Distribution::Fixed(1.0),
        "omega defaults to 1"
    );
    assert_eq!(
        s.inputs[8].dist,
        Distribution::Fixed(0.0),
        "gamma defaults to 0"
    );
    let again = parse_str(&s.resolved_toml()).expect("resolved study parses");
    assert_eq!(again, s, "resolved study round-trips");
}

#[test]
fn results_toml_leaves_out_what_cannot_change_results() {
    let base = parse_str(GROUPS).expect("valid");
    let relabelled = GROUPS.replace("name = \"groups\"", "name = \"other\"\nbackend = \"gpu\"");
    let relabelled =
        parse_str(&format!("{relabelled}[outputs]\nsamples_csv = false\n")).expect("valid");
    assert!(!relabelled.samples_csv, "samples_csv read");
    assert_ne!(
        base.resolved_toml(),
        relabelled.resolved_toml(),
        "the files differ"
    );
    assert_eq!(
        base.results_toml(),
        relabelled.results_toml(),
        "name, backend and samples_csv decide no result"
    );
    for changed in [
        GROUPS.replace("seed = 5", "seed = 6"),
        GROUPS.replace("samples = 1000", "samples = 1001"),
        GROUPS.replace("eta = 3.75", "eta = 3.5"),
    ] {
        let other = parse_str(&changed).expect("valid");
        assert_ne!(base.results_toml(), other.results_toml(), "{changed}");
    }
}

#[test]
fn simulated_study_options_round_trip() {
    let text = format!(
        "model = \"dualspin-sim\"\n{GROUPS}\n[options]\nrhs_budget = 500\nintegrator = \"rk4\"\nxi0 = 0.02\n"
    );
    let s = parse_str(&text).expect("valid");
    let o = s.sim_options().expect("simulation options");
    assert_eq!(
        (o.rhs_budget, o.integrator, o.xi0),
        (500, Integrator::Rk4, 0.02),
        "options read"
    );
    let again = parse_str(&s.resolved_toml()).expect("resolved study parses");
    assert_eq!(again, s, "resolved study keeps the options");
}

#[test]
fn overrides_replace_file_values() {
    let ov = Overrides {
        samples: Some(7),
        seed: Some(9),
        backend: Some(BackendChoice::Cpu),
        ..Overrides::default()
    };
    let s = parse(GROUPS, "t", &ov).expect("valid");
    assert_eq!(
        (s.samples, s.seed, s.backend),
        (7, 9, BackendChoice::Cpu),
        "overrides applied"
    );
    let ov = Overrides {
        samples: Some(0),
        ..Overrides::default()
    };
    let e = parse(GROUPS, "t", &ov).expect_err("zero samples");
    assert_eq!(
        e.problems[0].to_string(),
        "--samples = 0: must be in 1..=1099511627776",
        "message"
    );
}

#[test]
fn unknown_keys_are_named() {
    assert_problem(
        &format!("bogus = 1\n{GROUPS}"),
        "bogus = (key): unknown key",
    );
    assert_problem(
        &GROUPS.replace("rho = 0.0", "rho = 0.0\nzeta = 2"),
        "inputs.zeta = (key): unknown input",
    );
    assert_problem(
        &GROUPS.replace("max = 1.0 }", "max = 1.0, sd = 2 }"),
        "inputs.r.sd = (key): unknown key for dist = \"uniform\"",
    );
}

#[test]
fn wrong_types_are_named() {
    assert_problem(
        &GROUPS.replace("samples = 1000", "samples = \"many\""),
        "samples = \"many\": must be an integer, not a string",
    );
    assert_problem(
        &GROUPS.replace("sigma = 3.0", "sigma = true"),
        "inputs.sigma = true: must be a number or a distribution table",
    );
    assert_problem(
        &GROUPS.replace("samples = 1000", "samples = 0"),
        "samples = 0: must be an integer in 1..=",
    );
}

#[test]
fn distribution_parameters_are_checked() {
    assert_problem(
        &GROUPS.replace(
            "sigma = 3.0",
            "sigma = { dist = \"normal\", mean = 3.0, sd = -1.0 }",
        ),
        "inputs.sigma.sd = -1: must be >= 0",
    );
    assert_problem(
        &GROUPS.replace(
            "sigma = 3.0",
            "sigma = { dist = \"truncated_normal\", mean = 3.0, sd = 1.0, min = 5.0, max = 4.0 }",
        ),
        "inputs.sigma.min = 5: must be less than max = 4",
    );
    assert_problem(
        &GROUPS.replace(
            "sigma = 3.0",
            "sigma = { dist = \"uniform\", min = 2, max = 1 }",
        ),
        "inputs.sigma.max = 1: must be greater than min = 2",
    );
    assert_problem(
        &GROUPS.replace("sigma = 3.0", "sigma = { dist = \"weibull\" }"),
        "inputs.sigma.dist = weibull: dist must be one of",
    );
    assert_problem(
        &GROUPS.replace(
            "sigma = 3.0",
            "sigma = { dist = \"triangular\", min = 0, mode = 5, max = 1 }",
        ),
        "inputs.sigma.mode = 5: must satisfy min <= mode <= max",
    );
}

#[test]
fn group_rules_reject_only_meaningless_values() {
    assert_problem(
        &GROUPS.replace("beta1 = 0.8", "beta1 = -0.1"),
        "inputs.beta1 = -0.1: must be > 0",
    );
    assert_problem(
        &GROUPS.replace("beta2 = 0.6", "beta2 = 1.2"),
        "inputs.beta2 = 1.2: must be in (0, 1)",
    );
    assert_problem(
        &GROUPS.replace("alpha = 0.9", "alpha = 0.7"),
        "inputs.alpha (value) = 0.7: must exceed beta1 = 0.8",
    );
    // beta1 > 2 beta2 is unrealizable but accepted (the charts span such points).
    let s = parse_str(
        &GROUPS
            .replace("beta1 = 0.8", "beta1 = 1.3")
            .replace("alpha = 0.9", "alpha = 1.5")
            .replace("beta2 = 0.6", "beta2 = 0.5"),
    );
    assert!(
        s.is_ok(),
        "unrealizable groups are computed and flagged, not rejected"
    );
}

const PHYSICAL: &str = r#"
[inputs]
I = 620.0
J = 650.0
B1 = 560.0
B2 = 340.0
mA = 350.0
mB = 450.0
a = 0.35
b = 0.15
k = 1.0e5
c = 2.0e4
s = 0.0
Omega = 6.28
r = 0.3
"#;

#[test]
fn physical_rules_name_the_failed_rule() {
    assert!(
        parse_str(PHYSICAL).is_ok(),
        "nominal physical design is valid"
    );
    assert_problem(
        &PHYSICAL.replace("B2 = 340.0", "B2 = -340.0"),
        "inputs.B2 = -340: must be > 0",
    );
    assert_problem(
        &PHYSICAL.replace("J = 650.0", "J = 300.0"),
        "A2 = J - B2 - M (a+b)^2) = -89.21875: must be > 0",
    );
    assert_problem(
        &PHYSICAL
            .replace("B1 = 560.0", "B1 = 700.0")
            .replace("I = 620.0", "I = 760.0"),
        "B1 <= 2 B2 = 680",
    );
    assert_problem(
        &PHYSICAL.replace("Omega = 6.28", "Omega = 0"),
        "inputs.Omega = 0: must be > 0",
    );
    assert_problem(
        &PHYSICAL.replace("r = 0.3", "r = 1.5"),
        "inputs.r (value) = 1.5: must be in [0, 1]",
    );
    assert_problem(
        &PHYSICAL.replace("a = 0.35", "a = -0.1"),
        "inputs.a = -0.1: must be >= 0",
    );
    let allowed = format!("{PHYSICAL}\n[limit_state]\nallow_r_outside_unit = true\n")
        .replace("r = 0.3", "r = 1.5");
    assert!(
        parse_str(&allowed).is_ok(),
        "r outside [0, 1] when explicitly allowed"
    );
}

#[test]
fn all_problems_reported_at_once() {
    let ps = problems(
        &GROUPS
            .replace("beta1 = 0.8", "beta1 = -1")
            .replace("samples = 1000", "samples = -3")
            .replace("seed = 5", "seed = 1.5"),
    );
    assert_eq!(ps.len(), 3, "three problems in one report: {ps:?}");
}

#[test]
fn syntax_errors_keep_their_location() {
    let e = parse_str("samples = [").expect_err("syntax");
    let msg = e.to_string();
    assert!(msg.contains("line 1"), "TOML location kept: {msg}");
}

#[test]
fn stopping_defaults_to_the_only_limit_state_and_round_trips() {
    let s = parse_str(&format!("{GROUPS}\n[stopping]\ntarget_cov = 0.05\n")).expect("valid");
    let rule = s.stopping().expect("a stopping rule");
    assert_eq!(rule.limit_state(), "eq6_unstable", "the only limit state");
    assert_eq!(
        (
            rule.target_cov(),
            rule.target_half_width(),
            rule.min_samples()
        ),
        (Some(0.05), None, None),
        "as written"
    );
    let again = parse_str(&s.resolved_toml()).expect("resolved study parses");
    assert_eq!(again, s, "resolved study keeps the rule");
    assert!(
        s.resolved_toml().contains("limit_state = \"eq6_unstable\""),
        "the default is written out: {}",
        s.resolved_toml()
    );
    let other = parse_str(&format!("{GROUPS}\n[stopping]\ntarget_cov = 0.04\n")).expect("valid");
    assert_ne!(
        s.results_toml(),
        other.results_toml(),
        "the rule decides the results, so the hash covers it"
    );
    let none = parse_str(GROUPS).expect("valid");
    assert!(none.stopping().is_none() && !none.results_toml().contains("stopping"));
}

#[test]
fn stopping_holds_only_when_every_target_does() {
    use crate::stats::summarize;
    let text = format!(
        "{GROUPS}\n[limit_state]\nt_max = 50.0\n[stopping]\nlimit_state = \"t_max\"\n\
         target_cov = 0.1\ntarget_half_width = 0.01\nmin_samples = 2000\n"
    );
    let s = parse_str(&text).expect("valid");
    let rule = s.stopping().expect("a stopping rule");
    // 200 of 2000: CoV 0.067, Wilson half-width 0.013; 800 of 8000: 0.034 and 0.0066.
    assert!(
        !rule.holds(&summarize(200, 2000), 2000),
        "half-width too wide"
    );
    assert!(rule.holds(&summarize(800, 8000), 8000), "both targets hold");
    assert!(
        !rule.holds(&summarize(800, 8000), 1999),
        "before min_samples"
    );
    let rel = parse_str(&format!(
        "{GROUPS}\n[stopping]\ntarget_rel_half_width = 0.5\ntarget_cov = 0.9\n"
    ))
    .expect("valid");
    let rule = rel.stopping().expect("a stopping rule");
    for (k, n) in [(0, 1_000_000), (0, 0)] {
        assert!(
            !rule.holds(&summarize(k, n), n),
            "no failure (p_hat = 0 or no sample): relative targets are not met"
        );
    }
    assert!(rule.holds(&summarize(100, 1000), 1000), "met");
    let abs = parse_str(&format!(
        "{GROUPS}\n[stopping]\ntarget_half_width = 0.001\n"
    ))
    .expect("valid");
    let rule = abs.stopping().expect("a stopping rule");
    assert!(
        rule.holds(&summarize(0, 10_000), 10_000),
        "an absolute half-width can hold without a failure"
    );
    assert!(!rule.holds(&summarize(0, 0), 0), "but not without a sample");
}

#[test]
fn bad_stopping_tables_name_the_field() {
    let with = |table: &str| format!("{GROUPS}\n[limit_state]\nt_max = 50.0\n[stopping]\n{table}");
    for (table, needle) in [
        (
            "limit_state = \"t_max\"\ntarget_cov = -1",
            "stopping.target_cov = -1: must be in (0, 1)",
        ),
        (
            "limit_state = \"t_max\"\ntarget_cov = \"small\"",
            "stopping.target_cov = \"small\": must be a number, not a string",
        ),
        (
            "limit_state = \"t_max\"\ntarget_half_width = 0.5",
            "stopping.target_half_width = 0.5: must be in (0, 0.5)",
        ),
        (
            "limit_state = \"t_max\"\ntarget_rel_half_width = 1",
            "stopping.target_rel_half_width = 1: must be in (0, 1)",
        ),
        (
            "limit_state = \"t_max\"\ntarget_cov = 0.1\nmin_samples = 0",
            "stopping.min_samples = 0: must be an integer in 1..=",
        ),
        (
            "limit_state = \"t_max\"\ntarget_cov = 0.1\nmin_samples = 1.5",
            "stopping.min_samples = 1.5: must be an integer",
        ),
        (
            "limit_state = \"t_max\"\ntarget_cov = 0.1\nceiling = 3",
            "stopping.ceiling = (key): unknown key; allowed: limit_state, target_cov",
        ),
        (
            "limit_state = \"depth\"\ntarget_cov = 0.1",
            "stopping.limit_state = \"depth\": not a limit state of this study; choose from \
             eq6_unstable, t_max",
        ),
        (
            "limit_state = 3\ntarget_cov = 0.1",
            "stopping.limit_state = 3: must be a string",
        ),
        (
            "target_cov = 0.1",
            "stopping.limit_state = (missing): required when the study has more than one \
             limit state; choose from eq6_unstable, t_max",
        ),
        (
            "limit_state = \"t_max\"",
            "stopping = (table): give at least one of target_cov",
        ),
    ] {
        assert_problem(&with(table), needle);
    }
    assert_problem(
        &format!("stopping = 3\n{GROUPS}"),
        "stopping = an integer: must be a table",
    );
    // A rejected t_max is reported once, not again as an unknown id.
    let ps = problems(&format!(
        "{GROUPS}\n[limit_state]\nt_max = -5\n[stopping]\nlimit_state = \"t_max\"\ntarget_cov = 0.1\n"
    ));
    assert_eq!(ps.len(), 1, "{ps:?}");
}

/// Five dispersed groups (the others fixed), for the `[correlation]` tests.
const DISPERSED: &str = r#"
samples = 1000
seed = 5
[inputs]
alpha = { dist = "uniform", min = 0.85, max = 1.9 }
beta1 = 0.8
beta2 = 0.6
rho = { dist = "normal", mean = 0.0, sd = 0.5 }
sigma = { dist = "lognormal", mu = 1.0, sigma = 0.4 }
eta = { dist = "triangular", min = 1.0, mode = 2.0, max = 4.0 }
r = { dist = "uniform", min = 0.0, max = 1.0 }
"#;

fn with_correlation(table: &str) -> String {
    format!("{DISPERSED}{table}")
}

#[test]
fn correlation_pairs_make_the_copula_and_round_trip() {
    let s = parse_str(&with_correlation(
        "[correlation]\npairs = [[\"r\", \"alpha\", -0.5], [\"rho\", \"sigma\", 0.3], [\"eta\", \"sigma\", 0.0]]\n",
    ))
    .expect("valid");
    let c = s.correlation().expect("a correlation");
    // alpha, rho, sigma, r: eta's only pair is 0, so it is drawn alone.
    assert_eq!(c.copula().inputs(), [0, 3, 4, 6], "the correlated slots");
    let resolved = s.resolved_toml();
    assert!(
        resolved.contains(
            "[correlation]\nmethod = \"pearson\"\npairs = [[\"alpha\", \"r\", -0.5], [\"rho\", \"sigma\", 0.3]]"
        ),
        "nonzero pairs in slot order: {resolved}"
    );
    assert_eq!(parse_str(&resolved).expect("parses"), s, "round trip");
    // The short form is the Pearson table: a top-level key, before the first table.
    let short =
        format!("correlation = [[\"alpha\", \"r\", -0.5], [\"rho\", \"sigma\", 0.3]]\n{DISPERSED}");
    assert_eq!(parse_str(&short).expect("valid"), s, "the array alone");
    assert_problem(
        &with_correlation("correlation = [[\"alpha\", \"r\", -0.5]]\n"),
        "inputs.correlation = (key): unknown input for the nondimensional (groups) form; allowed: alpha, beta1, beta2, rho, sigma, eta, r, omega, gamma; the array form `correlation = [...]` must come before the first table",
    );
    let spearman = parse_str(&with_correlation(
        "[correlation]\nmethod = \"spearman\"\npairs = [[\"alpha\", \"r\", -0.5], [\"rho\", \"sigma\", 0.3]]\n",
    ))
    .expect("valid");
    assert!(
        spearman.resolved_toml().contains("method = \"spearman\""),
        "method resolved"
    );
    assert_ne!(
        spearman.results_toml(),
        s.results_toml(),
        "the method decides results"
    );
}

#[test]
fn a_correlation_of_zeros_is_no_correlation() {
    let base = parse_str(DISPERSED).expect("valid");
    assert!(base.correlation().is_none(), "none by default");
    assert!(
        !base.results_toml().contains("correlation"),
        "a study without the table hashes as before"
    );
    let zeros = parse_str(&with_correlation(
        "[correlation]\nmethod = \"spearman\"\npairs = [[\"alpha\", \"r\", 0.0]]\n",
    ))
    .expect("valid");
    assert_eq!(zeros, base, "all pairs 0: drawn as without the table");
    assert_eq!(zeros.results_toml(), base.results_toml(), "same hash");
}

#[test]
fn bad_correlation_tables_name_the_field() {
    let cases = [
        (
            "[correlation]\npairs = [[\"alpha\", \"r\", -0.5], [\"r\", \"alpha\", -0.4]]\n",
            "correlation.pairs[1] = [\"r\", \"alpha\", -0.4]: asymmetric: correlation.pairs[0] gives the same pair -0.5",
        ),
        (
            "[correlation]\npairs = [[\"alpha\", \"r\", -0.5], [\"r\", \"alpha\", -0.5]]\n",
            "correlation.pairs[1] = [\"r\", \"alpha\", -0.5]: repeats correlation.pairs[0]",
        ),
        (
            "[correlation]\npairs = [[\"alpha\", \"r\", 1.0]]\n",
            "correlation.pairs[0][2] = 1: must be in (-1, 1)",
        ),
        (
            "[correlation]\npairs = [[\"alpha\", \"A1\", 0.5]]\n",
            "correlation.pairs[0][1] = A1: not an input of this study; its dispersed inputs: alpha, rho, sigma, eta, r",
        ),
        (
            "[correlation]\npairs = [[\"beta1\", \"r\", 0.5]]\n",
            "correlation.pairs[0][0] = beta1: is fixed (0.8): only dispersed inputs can be correlated",
        ),
        (
            "[correlation]\npairs = [[\"r\", \"r\", 0.5]]\n",
            "must name two different inputs",
        ),
        (
            "[correlation]\npairs = [[\"r\", 0.5]]\n",
            "correlation.pairs[0] = [\"r\", 0.5]: must be [name, name, coefficient]",
        ),
        (
            "[correlation]\nmethod = \"kendall\"\npairs = [[\"alpha\", \"r\", 0.5]]\n",
            "correlation.method = \"kendall\": must be \"pearson\" or \"spearman\"",
        ),
        (
            "[correlation]\npair = [[\"alpha\", \"r\", 0.5]]\n",
            "correlation.pair = (key): unknown key; allowed: pairs, method",
        ),
        (
            "[correlation]\npairs = [[\"alpha\", \"rho\", -0.9], [\"rho\", \"r\", -0.9], [\"alpha\", \"r\", -0.9]]\n",
            "correlation.pairs = (matrix): must be positive definite: the smallest eigenvalue of the correlation matrix is -0.8000, along alpha (",
        ),
    ];
    for (table, needle) in cases {
        assert_problem(&with_correlation(table), needle);
    }
    for (top, needle) in [
        (
            "correlation = [[\"alpha\", \"r\", -1.5]]\n",
            "correlation[0][2] = -1.5: must be in (-1, 1)",
        ),
        (
            "correlation = 0.5\n",
            "correlation = a float: must be a table",
        ),
    ] {
        assert_problem(&format!("{top}{DISPERSED}"), needle);
    }
    // An input with a problem of its own is not reported again as unknown.
    let ps = problems(
        &with_correlation("[correlation]\npairs = [[\"alpha\", \"rho\", 0.5]]\n")
            .replace("sd = 0.5", "sd = -0.5"),
    );
    assert_eq!(ps, ["inputs.rho.sd = -0.5: must be >= 0"], "one problem");
    let ps = problems(&with_correlation(
        "[correlation]\nmethod = \"spearman\"\npairs = [[\"alpha\", \"rho\", -0.9], [\"rho\", \"r\", -0.9], [\"alpha\", \"r\", -0.9], [\"sigma\", \"eta\", 0.2]]\n",
    ));
    assert_eq!(ps.len(), 1, "one problem: {ps:?}");
    assert!(
        ps[0].contains("normal-score matrix 2 sin(pi rho_s / 6)")
            && ps[0].contains(
                "pairs among them: (alpha, rho) = -0.9, (alpha, r) = -0.9, (rho, r) = -0.9"
            )
            && !ps[0].contains("sigma ("),
        "the pairs that break it, not the others: {}",
        ps[0]
    );
}
