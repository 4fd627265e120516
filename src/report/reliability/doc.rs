//! The report as a document: sections of paragraphs, tables and figures, which `page.rs` writes
//! as HTML and `markdown.rs` as Markdown, so the two always hold the same tables.

/// One section of the report.
pub struct Section {
    /// The HTML anchor, and the stem of its figures' file names.
    pub id: &'static str,
    pub title: String,
    pub blocks: Vec<Block>,
}

/// A part of a section.
pub enum Block {
    Para(String),
    /// A paragraph set apart: the verdict's sentences and the banner of a partial run.
    Callout(String),
    Table(Table),
    /// Small tables side by side, each under its heading.
    Tables(Vec<(String, Table)>),
    /// Several figures side by side (one per row on paper).
    Figures(Vec<Figure>),
    /// Text shown verbatim, in a language Markdown names (`toml` for the study file, `sh` for
    /// commands).
    Verbatim(&'static str, String),
}

/// A table; each cell has its text and, for a number, the value it prints (the HTML keeps it
/// in `data-value` at full precision, so that a test can compare it with summary.json).
pub struct Table {
    pub head: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

pub struct Cell {
    pub text: String,
    pub value: Option<f64>,
}

impl Cell {
    pub fn text(text: impl Into<String>) -> Self {
        Self {
            text: text.into(),
            value: None,
        }
    }

    /// A number printed with `sig` significant digits.
    pub fn num(value: f64, sig: usize) -> Self {
        Self {
            text: sci(value, sig),
            value: Some(value),
        }
    }

    /// A count, with thin spaces between groups of three digits.
    pub fn count(n: u64) -> Self {
        Self {
            text: grouped(n),
            value: Some(n as f64),
        }
    }
}

/// A figure: an SVG document, what it shows in words (its text alternative) and a caption.
pub struct Figure {
    /// File stem of the SVG beside report.md.
    pub name: String,
    pub svg: String,
    pub alt: String,
    pub caption: String,
}

/// `x` with `sig` significant digits: fixed notation from 1e-3 to 1e5, else `2.571e-2`.
pub fn sci(x: f64, sig: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    if (-3..5).contains(&mag) {
        let decimals = (sig as i32 - 1 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        let s = format!("{x:.prec$e}", prec = sig.saturating_sub(1));
        s.replace("e-0", "e-").replace("e0", "e")
    }
}

/// `10000000` as `10 000 000`.
pub fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push('\u{2009}');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::{grouped, sci};

    #[test]
    fn numbers_print_with_the_digits_asked_for() {
        assert_eq!(sci(0.0257085, 4), "0.02571", "fixed from 1e-3");
        assert_eq!(sci(2.57085e-5, 3), "2.57e-5", "scientific below 1e-3");
        assert_eq!(sci(-123456.0, 3), "-1.23e5", "scientific from 1e5");
        assert_eq!(sci(60.0, 4), "60.00", "trailing digits kept");
        assert_eq!(sci(0.0, 4), "0", "zero");
        assert_eq!(
            grouped(10_000_000),
            "10\u{2009}000\u{2009}000",
            "groups of three"
        );
        assert_eq!(grouped(999), "999", "one group");
    }
}
