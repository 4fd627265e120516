//! `history.svg` as a user sees it: the title fits the canvas, and the legend gives T*_fit and
//! T in the unit the console prints, labelled.

use dispersion::report::svg::{BOLD_WIDTH, WIDTH, text_width};
use std::process::Command;

/// The value printed for `name` (`T*_fit     = 10.07 s`) and its unit.
fn printed<'a>(console: &'a str, name: &str) -> (f64, &'a str) {
    let line = console
        .lines()
        .find(|l| l.starts_with(name))
        .unwrap_or_else(|| panic!("{name} printed: {console}"));
    let mut words = line
        .split('=')
        .nth(1)
        .expect("name = value")
        .split_whitespace();
    let v = words.next().expect("a value").parse().expect("a number");
    (v, words.next().expect("a unit"))
}

/// The number after `prefix` in `svg`, and what follows it up to the end of the element.
fn legend<'a>(svg: &'a str, prefix: &str) -> (f64, &'a str) {
    let rest = &svg[svg
        .find(prefix)
        .unwrap_or_else(|| panic!("'{prefix}' in the SVG"))
        + prefix.len()..];
    let rest = &rest[..rest.find('<').expect("the element ends")];
    let (v, unit) = rest.split_once(' ').expect("a value and its unit");
    (v.parse().expect("a number"), unit)
}

/// An attribute of the element that starts at `el`.
fn attr(el: &str, name: &str) -> f64 {
    let at = el.find(&format!(" {name}=\"")).expect("attribute") + name.len() + 3;
    el[at..at + el[at..].find('"').expect("quoted")]
        .parse()
        .expect("a number")
}

fn simulate(out: &std::path::Path, omega: Option<&str>) -> (String, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_dispersion"));
    c.args([
        "simulate",
        "dualspin",
        "--alpha",
        "1.2345678",
        "--beta1",
        "1.1234567",
    ])
    .args([
        "--beta2",
        "0.81234567",
        "--rho",
        "-0.0123456789",
        "--r",
        "0.3333333",
    ])
    .args(["--sigma", "1.5123456789", "--eta", "1.3612345678"])
    .args([
        "--gamma",
        "0.0512345678",
        "--out",
        out.to_str().expect("utf8"),
    ]);
    if let Some(w) = omega {
        c.args(["--omega", w]);
    }
    let o = c.output().expect("the binary starts");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let svg = std::fs::read_to_string(out.join("history.svg")).expect("history.svg");
    (String::from_utf8_lossy(&o.stdout).into_owned(), svg)
}

#[test]
fn history_svg_title_fits_and_legend_units_match_the_console() {
    let dir = tempfile::tempdir().expect("tempdir");
    for (omega, unit) in [(Some("6.3"), "s"), (None, "(1/Ω)")] {
        let (console, svg) = simulate(&dir.path().join(unit), omega);
        // The title (the one bold text) lies inside the canvas.
        let bold = svg.find("font-weight=\"bold\"").expect("a bold title");
        let el = &svg[svg[..bold].rfind("<text").expect("its element")..];
        let text = &el[el.find('>').expect("tag") + 1..el.find("</text>").expect("closed")];
        let (x, size) = (attr(el, "x"), attr(el, "font-size"));
        let half = 0.5 * BOLD_WIDTH * text_width(text, size);
        assert!(
            x - half >= 0.0 && x + half <= WIDTH,
            "title '{text}' spans [{}, {}] of [0, {WIDTH}]",
            x - half,
            x + half
        );
        for (name, prefix) in [("T*_fit", "T*_fit = "), ("T (Eq. 5)", "/T, T = ")] {
            let (v, console_unit) = printed(&console, name);
            let (shown, svg_unit) = legend(&svg, prefix);
            assert_eq!(svg_unit, unit, "{name}: legend unit");
            assert_eq!(
                console_unit,
                if omega.is_some() { "s" } else { "1/Omega" },
                "{name}: console unit"
            );
            assert!(
                (shown - v).abs() <= 5e-5,
                "{name}: legend {shown} {svg_unit}, console {v} {console_unit}"
            );
        }
        let axis = if omega.is_some() {
            ">t (s)<"
        } else {
            ">τ = Ω t (units of 1/Ω)<"
        };
        assert!(svg.contains(axis), "time axis '{axis}' labelled");
    }
}
