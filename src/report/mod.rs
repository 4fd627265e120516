//! Exporters: each returns text or bytes; the command layer writes the files.

pub mod cases;
pub mod chart;
pub mod curves;
pub mod history;
pub mod method_summary;
pub mod reliability;
pub mod samples_csv;
pub mod summary;
pub mod svg;
pub mod table1;

use crate::model::dualspin::sim::Status;

/// Append `v` to a CSV line in the shortest form that reads back to the same f32 (ryu:
/// identical bits give identical text; NaN and infinities print as `NaN`, `inf`, `-inf`).
pub fn push_f32(line: &mut String, v: f32) {
    line.push_str(ryu::Buffer::new().format(v));
}

/// The `dispersion simulate dualspin` line of a dual-spin sample whose record `value` reads by
/// column name: the groups it draws its trajectory from, each as its f32 prints.
pub fn simulate_line(value: impl Fn(&str) -> Option<f32>) -> String {
    let mut line = String::from("dispersion simulate dualspin");
    for name in [
        "alpha", "beta1", "beta2", "rho", "r", "sigma", "eta", "gamma",
    ] {
        if let Some(v) = value(name) {
            line.push_str(&format!(" --{name} "));
            push_f32(&mut line, v);
        }
    }
    line
}

/// The word for a status in outputs.
pub fn status_name(s: Status) -> &'static str {
    match s {
        Status::Ok => "ok",
        Status::Capped => "capped",
        Status::Undetermined => "undetermined",
        Status::Diverged => "diverged",
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn floats_read_back_to_the_same_bits() {
        let values = [
            0.0f32,
            -0.0,
            1.0,
            0.1,
            1e-5,
            336_865_020.0,
            f32::MIN_POSITIVE,
            1e-45,
            f32::MAX,
            -2.5e-3,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        for v in values {
            let mut s = String::new();
            super::push_f32(&mut s, v);
            let back: f32 = s.parse().expect("the text parses as f32");
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e} printed as {s}");
        }
        let mut s = String::new();
        super::push_f32(&mut s, f32::NAN);
        assert_eq!(s, "NaN", "NaN text");
    }
}
