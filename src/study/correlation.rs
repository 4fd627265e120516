//! The `[correlation]` table of a study file, both ways: pairs of dispersed inputs with their
//! correlation, checked (two different inputs that exist and are dispersed, each pair once,
//! coefficients in (-1, 1), a positive definite matrix) and turned into the study's Gaussian
//! copula; and the resolved form, the nonzero pairs in slot order.

use super::Input;
use super::problems::{Ctx, number, type_name};
use crate::sampling::copula::{Copula, pearson_of_spearman};

/// What the coefficients of the pairs measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Pearson correlation of the normal scores (the copula's own parameter).
    Pearson,
    /// Spearman rank correlation of the inputs, `2 sin(pi rho_s / 6)` as a normal-score one.
    Spearman,
}

impl Method {
    fn name(self) -> &'static str {
        match self {
            Method::Pearson => "pearson",
            Method::Spearman => "spearman",
        }
    }
}

/// The correlation of a study's inputs: the nonzero pairs as written and their copula.
#[derive(Debug, Clone, PartialEq)]
pub struct Correlation {
    method: Method,
    /// `(slot a, slot b, coefficient)` with `a < b`, in slot order.
    pairs: Vec<(usize, usize, f64)>,
    copula: Copula,
}

impl Correlation {
    /// The pairs as `(slot a, slot b, coefficient)`, `a < b`, in slot order.
    pub fn pairs(&self) -> &[(usize, usize, f64)] {
        &self.pairs
    }

    /// Whether the coefficients are Spearman's (else Pearson's of the normal scores).
    pub fn is_spearman(&self) -> bool {
        self.method == Method::Spearman
    }

    /// The copula that draws the correlated inputs.
    pub fn copula(&self) -> &Copula {
        &self.copula
    }

    /// The resolved `[correlation]` table.
    pub(super) fn to_toml(&self, inputs: &[Input]) -> toml::Table {
        let mut t = toml::Table::new();
        t.insert("method".into(), self.method.name().into());
        let pairs: Vec<toml::Value> = self
            .pairs
            .iter()
            .map(|&(a, b, r)| {
                toml::Value::Array(vec![inputs[a].name.into(), inputs[b].name.into(), r.into()])
            })
            .collect();
        t.insert("pairs".into(), pairs.into());
        t
    }
}

const PAIR_SHAPE: &str = "must be [name, name, coefficient], e.g. [\"C0\", \"S\", -0.8]";

/// Read `correlation`: a table `{ pairs = [...], method = "pearson" | "spearman" }` or, for
/// short, the array of pairs alone (Pearson). `None` when it is absent, has a problem (pushed
/// to `cx`) or correlates nothing (every coefficient 0): such a study draws as one without it.
pub(super) fn parse_correlation(
    cx: &mut Ctx,
    v: Option<&toml::Value>,
    inputs: &[Input],
) -> Option<Correlation> {
    let (field, pairs, method) = match v? {
        toml::Value::Array(a) => ("correlation".to_string(), a, Method::Pearson),
        toml::Value::Table(t) => {
            for k in t.keys().filter(|k| *k != "pairs" && *k != "method") {
                cx.push(
                    format!("correlation.{k}"),
                    "(key)",
                    "unknown key; allowed: pairs, method",
                );
            }
            let method = match t.get("method") {
                None => Method::Pearson,
                Some(toml::Value::String(s)) if s == "pearson" => Method::Pearson,
                Some(toml::Value::String(s)) if s == "spearman" => Method::Spearman,
                Some(v) => {
                    cx.push(
                        "correlation.method",
                        v,
                        "must be \"pearson\" or \"spearman\"",
                    );
                    Method::Pearson
                }
            };
            match t.get("pairs") {
                Some(toml::Value::Array(a)) => ("correlation.pairs".to_string(), a, method),
                Some(v) => {
                    cx.push(
                        "correlation.pairs",
                        v,
                        "must be an array of [name, name, coefficient]",
                    );
                    return None;
                }
                None => {
                    cx.push(
                        "correlation.pairs",
                        "(missing)",
                        "required: an array of [name, name, coefficient]",
                    );
                    return None;
                }
            }
        }
        v => {
            cx.push(
                "correlation",
                type_name(v),
                "must be a table { pairs = [...], method = ... } or an array of [name, name, coefficient]",
            );
            return None;
        }
    };
    let n0 = cx.problems.len();
    let mut read: Vec<(usize, usize, f64, usize)> = Vec::new();
    for (i, p) in pairs.iter().enumerate() {
        let f = format!("{field}[{i}]");
        let Some(pair) = read_pair(cx, &f, p, inputs) else {
            continue;
        };
        let (a, b, r) = pair;
        if let Some(&(_, _, r0, i0)) = read.iter().find(|q| (q.0, q.1) == (a.min(b), a.max(b))) {
            let why = if r0 == r {
                format!("repeats {field}[{i0}]; give each pair once")
            } else {
                format!(
                    "asymmetric: {field}[{i0}] gives the same pair {r0}; the matrix is symmetric, give each pair once"
                )
            };
            cx.push(f, p, &why);
            continue;
        }
        read.push((a.min(b), a.max(b), r, i));
    }
    if cx.problems.len() > n0 {
        return None;
    }
    read.retain(|q| q.2 != 0.0);
    read.sort_by_key(|q| (q.0, q.1));
    if read.is_empty() {
        return None;
    }
    let pairs: Vec<(usize, usize, f64)> = read.iter().map(|&(a, b, r, _)| (a, b, r)).collect();
    let mut slots: Vec<usize> = pairs.iter().flat_map(|&(a, b, _)| [a, b]).collect();
    slots.sort_unstable();
    slots.dedup();
    let m = slots.len();
    let mut corr = vec![0.0; m * m];
    for j in 0..m {
        corr[j * m + j] = 1.0;
    }
    for &(a, b, r) in &pairs {
        let (i, j) = (pos(&slots, a), pos(&slots, b));
        let r = match method {
            Method::Pearson => r,
            Method::Spearman => pearson_of_spearman(r),
        };
        corr[i * m + j] = r;
        corr[j * m + i] = r;
    }
    match Copula::new(slots.clone(), &corr) {
        Ok(copula) => Some(Correlation {
            method,
            pairs,
            copula,
        }),
        Err(e) => {
            // The inputs the eigenvector of the offending eigenvalue lies along, and their pairs.
            let along: Vec<usize> = (0..m).filter(|&k| e.vector[k].abs() >= 0.2).collect();
            let names: Vec<String> = along
                .iter()
                .map(|&k| format!("{} ({:.2})", inputs[slots[k]].name, e.vector[k]))
                .collect();
            let involved: Vec<String> = pairs
                .iter()
                .filter(|&&(a, b, _)| {
                    along.contains(&pos(&slots, a)) && along.contains(&pos(&slots, b))
                })
                .map(|&(a, b, r)| format!("({}, {}) = {r}", inputs[a].name, inputs[b].name))
                .collect();
            let matrix = match method {
                Method::Pearson => "the correlation matrix",
                Method::Spearman => "the normal-score matrix 2 sin(pi rho_s / 6)",
            };
            cx.push(
                field,
                "(matrix)",
                &format!(
                    "must be positive definite: the smallest eigenvalue of {matrix} is {:.4}, along {}; pairs among them: {}",
                    e.eigenvalue,
                    names.join(", "),
                    involved.join(", ")
                ),
            );
            None
        }
    }
}

fn pos(slots: &[usize], slot: usize) -> usize {
    slots
        .iter()
        .position(|&s| s == slot)
        .expect("invariant: every paired slot is a copula input")
}

/// One `[name, name, coefficient]`: the two inputs' slots and the coefficient, or `None`
/// with its problems pushed.
fn read_pair(
    cx: &mut Ctx,
    f: &str,
    p: &toml::Value,
    inputs: &[Input],
) -> Option<(usize, usize, f64)> {
    let items = match p {
        toml::Value::Array(a) if a.len() == 3 => a,
        _ => {
            cx.push(f, p, PAIR_SHAPE);
            return None;
        }
    };
    let (Some(na), Some(nb), Some(r)) = (items[0].as_str(), items[1].as_str(), number(&items[2]))
    else {
        cx.push(f, p, PAIR_SHAPE);
        return None;
    };
    let n0 = cx.problems.len();
    let mut slot_of = |k: usize, name: &str| {
        let dispersed: Vec<&str> = inputs
            .iter()
            .filter(|x| !x.dist.is_fixed())
            .map(|x| x.name)
            .collect();
        let own_problem = format!("inputs.{name}");
        match inputs.iter().position(|x| x.name == name) {
            // An input left out for a problem of its own, already reported.
            None if cx.problems.iter().any(|p| {
                p.field == own_problem || p.field.starts_with(&format!("{own_problem}."))
            }) =>
            {
                None
            }
            None => {
                cx.push(
                    format!("{f}[{k}]"),
                    name,
                    &format!(
                        "not an input of this study; its dispersed inputs: {}",
                        dispersed.join(", ")
                    ),
                );
                None
            }
            Some(s) if inputs[s].dist.is_fixed() => {
                cx.push(
                    format!("{f}[{k}]"),
                    name,
                    &format!(
                        "is fixed ({}): only dispersed inputs can be correlated",
                        inputs[s].dist.mean()
                    ),
                );
                None
            }
            Some(s) => Some(s),
        }
    };
    let (a, b) = (slot_of(0, na), slot_of(1, nb));
    if !(r.abs() < 1.0) {
        cx.push(format!("{f}[2]"), r, "must be in (-1, 1)");
    }
    if na == nb {
        cx.push(
            f,
            p,
            "must name two different inputs (an input's correlation with itself is 1)",
        );
    }
    match (a, b) {
        (Some(a), Some(b)) if cx.problems.len() == n0 => Some((a, b, r)),
        _ => None,
    }
}
