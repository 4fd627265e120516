//! The SVG markup of single elements: escaped text, pixel numbers, stroke attributes, markers
//! and `<text>` labels.

use super::style::{Color, Marker, Stroke, TextStyle};
use std::fmt::Write as _;

/// Escapes text for XML content and attribute values, and drops the control characters that
/// XML 1.0 does not allow at all.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(c),
            c if c.is_control() => {}
            c => out.push(c),
        }
    }
    out
}

/// A pixel coordinate with two decimals; `-0.00` is written as `0.00` so that output does not
/// depend on the sign of a rounded zero.
pub(super) fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    if s == "-0.00" { "0.00".to_owned() } else { s }
}

pub(super) fn points_attr(pts: &[(f64, f64)]) -> String {
    let mut s = String::with_capacity(pts.len() * 16);
    for (k, &(x, y)) in pts.iter().enumerate() {
        if k > 0 {
            s.push(' ');
        }
        s.push_str(&num(x));
        s.push(',');
        s.push_str(&num(y));
    }
    s
}

pub(super) fn stroke_attrs(s: &Stroke) -> String {
    let mut a = format!(
        r#"stroke="{}" stroke-width="{}" stroke-linejoin="round""#,
        s.color,
        num(s.width)
    );
    if let Some(d) = s.dash.array() {
        let _ = write!(a, r#" stroke-dasharray="{d}""#);
    }
    a
}

pub(super) fn marker_svg(s: &mut String, m: Marker, c: Color, size: f64, (x, y): (f64, f64)) {
    let h = 0.5 * size;
    let _ = match m {
        Marker::Circle => writeln!(
            s,
            r#"<circle cx="{}" cy="{}" r="{}" fill="{c}"/>"#,
            num(x),
            num(y),
            num(h)
        ),
        Marker::Square => writeln!(
            s,
            r#"<rect x="{}" y="{}" width="{w}" height="{w}" fill="{c}"/>"#,
            num(x - h),
            num(y - h),
            w = num(size)
        ),
        Marker::Diamond => writeln!(
            s,
            r#"<polygon points="{}" fill="{c}"/>"#,
            points_attr(&[(x, y - h), (x + h, y), (x, y + h), (x - h, y)])
        ),
        Marker::Cross => writeln!(
            s,
            r#"<path d="M{} {}L{} {}M{} {}L{} {}" stroke="{c}" stroke-width="1.5" fill="none"/>"#,
            num(x - h),
            num(y - h),
            num(x + h),
            num(y + h),
            num(x - h),
            num(y + h),
            num(x + h),
            num(y - h)
        ),
    };
}

/// One `<text>` with its vertical centre at `(x, y)`, optionally rotated about that point.
pub(super) fn text_svg(
    s: &mut String,
    (x, y): (f64, f64),
    text: &str,
    st: &TextStyle,
    rotate: Option<f64>,
) {
    // 0.35 em below the centre is the baseline of mixed-case text; renderers differ in their
    // support of dominant-baseline, so the offset is explicit.
    let base = y + 0.35 * st.size;
    let _ = write!(
        s,
        r#"<text x="{}" y="{}" font-size="{}" fill="{}" text-anchor="{}""#,
        num(x),
        num(base),
        num(st.size),
        st.color,
        st.anchor.svg()
    );
    if st.bold {
        s.push_str(r#" font-weight="bold""#);
    }
    if st.halo {
        let _ = write!(
            s,
            r#" stroke="{}" stroke-width="3" stroke-linejoin="round" paint-order="stroke""#,
            Color::WHITE
        );
    }
    if let Some(deg) = rotate {
        let _ = write!(
            s,
            r#" transform="rotate({} {} {})""#,
            num(deg),
            num(x),
            num(y)
        );
    }
    let _ = writeln!(s, ">{}</text>", escape(text));
}
