//! The dual-spin golden cases of `tests/data/dualspin_golden.json`, read in one place: by the
//! integration tests (as `common::golden`) and by the crate's unit tests (as
//! `model::dualspin::golden`, the file compiled in so that they do no file I/O). The parent module
//! provides `Groups`, the f64 groups of `model::dualspin::eom`.
#![allow(
    dead_code,
    reason = "each test binary reads a different subset of the fields"
)]

use super::Groups;
use serde_json::Value;
use std::sync::LazyLock;

/// One golden case: inputs, analytic block, DOP853 reference, RK4 checks and tolerances. Each
/// triple is (T*_37, T*_fit, P*).
pub struct Case {
    pub id: String,
    pub groups: Groups,
    /// Eq. 4.
    pub lambda: f64,
    /// Eq. 2c.
    pub cap_lambda: f64,
    pub t_eq5: f64,
    pub t_min_eq8: f64,
    pub p_eq27: f64,
    pub eq6_stable: bool,
    /// The DOP853 reference.
    pub reference: [f64; 3],
    /// The f64 RK4 check and its steps and step.
    pub rk4: [f64; 3],
    pub rk4_steps: u64,
    pub rk4_h: f64,
    /// The f32 RK4 check on the delta state `u1 - rho`.
    pub f32_delta: [f64; 3],
    pub t_lin: f64,
    pub p_lin: f64,
    pub dtau: f64,
    pub tau_stop: f64,
    pub max_bending: f64,
    pub rel_tol: [f64; 3],
}

/// The cases of the file in the repository, in file order.
pub static CASES: LazyLock<Vec<Case>> =
    LazyLock::new(|| parse(include_str!("../data/dualspin_golden.json")));

/// The cases of a golden file's text, in file order.
pub fn parse(text: &str) -> Vec<Case> {
    let file: Value = serde_json::from_str(text).expect("golden JSON parses");
    file["cases"]
        .as_array()
        .expect("golden cases")
        .iter()
        .map(case)
        .collect()
}

/// The number at `v[key]`.
fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("golden field {key}"))
}

/// The `T37`, `Tfit`, `P` triple of `v`.
fn triple(v: &Value) -> [f64; 3] {
    [num(v, "T37"), num(v, "Tfit"), num(v, "P")]
}

/// One entry of the file's `cases` array.
fn case(c: &Value) -> Case {
    let (inputs, analytic, reference) = (&c["inputs"], &c["analytic"], &c["reference"]);
    let rk4 = &c["rk4_check"]["f64"];
    Case {
        id: c["id"].as_str().expect("golden id").to_owned(),
        groups: Groups {
            alpha: num(inputs, "alpha"),
            beta1: num(inputs, "beta1"),
            beta2: num(inputs, "beta2"),
            gamma: num(inputs, "gamma"),
            rho: num(inputs, "rho"),
            r: num(inputs, "r"),
            sigma: num(inputs, "sigma"),
            eta: num(inputs, "eta"),
        },
        lambda: num(analytic, "lambda_"),
        cap_lambda: num(analytic, "Lambda"),
        t_eq5: num(analytic, "T_eq5"),
        t_min_eq8: num(analytic, "Tmin_eq8"),
        p_eq27: num(analytic, "P_eq27"),
        eq6_stable: analytic["eq6_stable"].as_bool().expect("golden eq6_stable"),
        reference: triple(reference),
        rk4: triple(rk4),
        rk4_steps: rk4["nsteps"].as_u64().expect("golden nsteps"),
        rk4_h: num(rk4, "h"),
        f32_delta: triple(&c["rk4_check"]["f32_delta"]),
        t_lin: num(reference, "T_lin"),
        p_lin: num(reference, "P_lin"),
        dtau: num(reference, "dtau"),
        tau_stop: num(reference, "tau_stop"),
        max_bending: num(reference, "max_bending_rad"),
        rel_tol: triple(&c["rel_tol"]),
    }
}
