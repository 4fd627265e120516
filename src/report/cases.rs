//! The outputs of the case commands (`eval dualspin`, `eval penetration`, `simulate dualspin`):
//! each output row is the case file's row as read, then its results.

use crate::kernels::energy_sink::{N_OUTPUTS, OUTPUT_NAMES, flags};
use crate::model::dualspin::outcome::Outcome;
use crate::model::dualspin::sim::RHS_PER_STEP;
use crate::model::penetration::Outputs;
use crate::report::{push_f32, status_name};
use std::fmt::Write as _;

/// The first line of an output: the case file's columns as given, then `outputs`.
pub fn output_header(header: &[String], outputs: &str) -> String {
    format!("{},{outputs}\n", header.join(","))
}

/// Append a row as read (its trimmed fields, comma-separated), the start of its output row.
pub fn push_row(out: &mut String, rec: &csv::StringRecord) {
    for (i, field) in rec.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str(field);
    }
}

/// The energy-sink outputs `eval dualspin` writes, in this order (`T` and `P` in the units of
/// seconds, as the kernel gives it), and then its flags.
const DUALSPIN_OUTPUTS: [&str; 5] = ["lambda", "Lambda", "T", "T_abs_min", "P"];

/// The first line of `eval dualspin`'s output: the input columns, then the outputs.
pub fn dualspin_header(header: &[String]) -> String {
    output_header(
        header,
        &format!("{},stable,unrealizable", DUALSPIN_OUTPUTS.join(",")),
    )
}

/// The output rows of evaluated dual-spin cases: each row as read, then the outputs of its
/// energy-sink record (`words` per row, the inputs first).
pub fn dualspin_rows(rows: &[String], records: &[u32], words: usize, n_inputs: usize) -> String {
    let words_of = DUALSPIN_OUTPUTS.map(|name| {
        n_inputs
            + OUTPUT_NAMES
                .iter()
                .position(|n| *n == name)
                .expect("an energy-sink output")
    });
    let mut s = String::new();
    for (row, rec) in rows.iter().zip(records.chunks_exact(words)) {
        s.push_str(row);
        for w in words_of {
            s.push(',');
            push_f32(&mut s, f32::from_bits(rec[w]));
        }
        let fl = rec[n_inputs + N_OUTPUTS - 1];
        s.push_str(&format!(
            ",{},{}\n",
            u8::from(fl & flags::STABLE != 0),
            fl >> flags::UNREALIZABLE_SHIFT
        ));
    }
    s
}

/// The columns `eval penetration` appends to the input columns.
pub const PENETRATION_OUTPUTS: &str = "u_p,eps_l,rho_l,B1,B2,p_s,mu,v0,q_t,q_t_over_D,shallow_stop";

/// Append the outputs of one penetration case to its row, and end the line.
pub fn push_penetration(row: &mut String, o: &Outputs) {
    for v in [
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
    ] {
        let _ = write!(row, ",{v}");
    }
    let _ = writeln!(row, ",{}", u8::from(o.shallow_stop));
}

/// The columns `simulate dualspin --input` appends to the input columns.
const SIMULATE_OUTPUTS: &str = "T,T_lin,T_fit,T_37,P,P_star,status,rhs";

/// The batch CSV of `simulate dualspin --input`: the rows as read, then [`SIMULATE_OUTPUTS`],
/// times divided by each row's Omega.
pub fn simulate_rows(
    header: &[String],
    raw: &[Vec<String>],
    outcomes: &[Outcome],
    omegas: &[f64],
) -> String {
    let mut s = output_header(header, SIMULATE_OUTPUTS);
    for ((row, o), om) in raw.iter().zip(outcomes).zip(omegas) {
        let r = &o.sim;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            row.join(","),
            o.t_eq5 / om,
            r.t_lin / om,
            r.t_fit / om,
            r.t_37 / om,
            o.p_eq27 / om,
            r.p_star / om,
            status_name(r.status),
            RHS_PER_STEP * r.steps
        );
    }
    s
}

/// The console text of one simulated case: its times divided by `omega`, in `unit`.
pub fn simulate_text(o: &Outcome, omega: f64, unit: &str) -> String {
    let s = &o.sim;
    let mut text = format!(
        "dualspin trajectory (f32 twin): {}\n",
        super::history::describe(&o.groups)
    );
    for (name, v) in [
        ("T (Eq. 5)", o.t_eq5),
        ("T_lin", s.t_lin),
        ("T*_fit", s.t_fit),
        ("T*_37", s.t_37),
        ("P (Eq. 27)", o.p_eq27),
        ("P*", s.p_star),
    ] {
        let _ = writeln!(text, "{name:<11} = {} {unit}", v / omega);
    }
    let _ = writeln!(text, "{:<11} = {}", "status", status_name(s.status));
    let _ = writeln!(text, "{:<11} = {}", "rhs", RHS_PER_STEP * s.steps);
    text
}
